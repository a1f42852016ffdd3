"""The paper's rain fill in any vessel: the particles, in their drawn (species-mixed)
order, are released layer after layer from the sites of the fill region's top lattice
layer, each layer once the one before has fallen a pitch below it, with a downward
start speed so that layers follow each other quickly (they never meet in flight:
all fall with the same acceleration). With fill.height the rain stops once the bed
will reach that height (gasgrain.bed.fill_height)."""

from __future__ import annotations

import math

import numpy as np
from mpi4py import MPI

from gasgrain.bed import fill_height

#: Rain-fill checks per pitch of fall at the release speed.
CHECKS_PER_PITCH = 4
#: A layer that has not fallen a pitch in this long rests on a bed that reaches the
#: release height [s].
STUCK_AFTER = 0.5
#: fill.height: the longest wait for the released particles to land before the bed's
#: packing is taken as it stands [s].
LANDING_WAIT = 1.0


class FillError(RuntimeError):
    """A fill that cannot place its particles; the message says what to change."""


class Rain:
    def __init__(self, run, speed: float) -> None:
        self.run, self.speed = run, speed
        p = run.particles
        self.sites, self.n = p.x, len(p.d)
        self.up = run.up
        self.pitch = run.scene.fill.pitch * float(p.d.max())
        self.jitter = run.scene.fill.jitter * float(p.d.max())
        self.release_height = float((self.sites @ self.up).max())
        self.next = 0  # the first particle not released yet
        self.layer_start = -1  # the first particle of the last layer
        self.released_at = 0.0
        self.rng = np.random.default_rng([run.scene.fill.seed, 2])
        self.check_every = self.pitch / CHECKS_PER_PITCH / max(speed, 0.1)
        # fill.height: released until the bed will reach it (the rest of the draw left out)
        self.volume = (fill_height.VolumeBelow(run.geometry, self.up)
                       if run.scene.fill.height else None)

    @property
    def done(self) -> bool:
        return self.next >= self.n

    def release(self) -> None:
        """The next layer, if the last one has fallen a pitch (collective)."""
        if self.done:
            return
        if not self._clear():
            if self.run.sim.time - self.released_at > STUCK_AFTER:
                raise FillError(f"rain fill: the bed reaches the release height (the fill "
                                f"region's top) with {self.next} of {self.n} particles in; "
                                f"raise fill.region_hi, or give fewer particles")
            return
        k = min(len(self.sites), self.n - self.next)
        if self.volume is not None:
            waited = self.run.sim.time - self.released_at > LANDING_WAIT
            more = fill_height.still_to_release(self.run, self.next, len(self.sites),
                                                self.volume, waited)
            if more is None:  # (what is falling may change the estimate)
                return
            if more == 0:
                self.n = self.next
                return
            k = min(k, more)
        self.released_at = self.run.sim.time
        sites = self.sites[self.rng.permutation(len(self.sites))[:k]]
        # each layer shifted afresh across gravity: a sphere released right above the
        # one below would come to rest on it (columns of spheres)
        shift = self.rng.uniform(-self.jitter, self.jitter, sites.shape)
        sites = sites + shift - np.outer(shift @ self.up, self.up)
        rows = np.arange(self.next, self.next + k)
        self.run.add_particles(rows, sites, -self.speed * self.up)
        self.layer_start, self.next = self.next, self.next + k

    def _clear(self) -> bool:
        if self.layer_start < 0:
            return True
        sim = self.run.sim
        mine = sim.ids >= self.layer_start  # ids number the particles in release order
        highest = float((sim.positions[mine] @ self.up).max()) if mine.any() else -math.inf
        highest = self.run.comm.allreduce(highest, op=MPI.MAX)
        return highest < self.release_height - self.pitch
