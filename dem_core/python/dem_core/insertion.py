"""Filling a box the paper's way: lattice layers created at the top, falling under
gravity, until the settled bed reaches a target height."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dem_core.packing import bed_surface_height
from dem_core.simulation import Simulation


def lattice_layer(lo, hi, y: float, diameter: float, spacing: float,
                  jitter: float = 0.0, rng: np.random.Generator | None = None) -> np.ndarray:
    """Centres of one horizontal square lattice layer at height y inside [lo, hi] (x, z),
    keeping a gap of (spacing - diameter)/2 to the walls. `jitter` displaces each centre
    laterally by up to that fraction of the free gap, to break the lattice symmetry."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    free = spacing - diameter
    axes = []
    for a in (0, 2):
        n = int(np.floor((hi[a] - lo[a] - diameter - free) / spacing)) + 1
        if n < 1:
            raise ValueError(f"box is narrower than one lattice spacing in axis {a}")
        span = (n - 1) * spacing
        start = 0.5 * (lo[a] + hi[a]) - 0.5 * span
        axes.append(start + spacing * np.arange(n))
    gx, gz = np.meshgrid(*axes, indexing="ij")
    pts = np.column_stack([gx.ravel(), np.full(gx.size, y), gz.ravel()])
    if jitter > 0.0:
        rng = rng or np.random.default_rng(0)
        pts[:, [0, 2]] += rng.uniform(-0.5, 0.5, (len(pts), 2)) * jitter * free
    return pts


@dataclass
class RainFill:
    """The paper's fill. Layers of spheres on a square lattice of pitch `spacing` x d
    are created at the top of the box with downward speed `inlet_speed` (a faster
    start than rest, so layers follow each other quickly; they never meet in flight
    since all fall with the same acceleration), one layer each time the previous one
    has fallen a pitch. Creation stops when the bed, once what is still falling has
    landed at the packing of the settled part, would reach `target_height`; the run
    then continues until the largest speed is below `rest_speed`.
    `materials` (names) and their number `fractions` give each sphere its material, drawn
    at random per sphere; `density` None takes each material's density.
    """

    diameter: float
    density: float | None
    target_height: float
    spacing: float = 1.2
    inlet_speed: float = 1.0
    jitter: float = 0.5
    rest_speed: float = 0.01
    settled_speed: float = 0.1
    max_time: float = 5.0
    seed: int = 0
    materials: tuple = ()
    fractions: tuple = ()

    def run(self, sim: Simulation, lo, hi, progress=None) -> None:
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        d, r = self.diameter, 0.5 * self.diameter
        pitch = self.spacing * d
        y_new = hi[1] - 0.5 * pitch
        rng = np.random.default_rng(self.seed)
        mix = np.random.default_rng([self.seed, 1])  # materials: apart from the positions' draws
        area = (hi[0] - lo[0]) * (hi[2] - lo[2])
        vp = np.pi / 6.0 * d ** 3
        last_ids = None
        filling = True
        t_end = sim.time + self.max_time
        # check four times per pitch of fall at the inlet speed
        chunk_time = 0.25 * pitch / max(self.inlet_speed, 0.1)
        while sim.time < t_end:
            if filling and self._layer_clear(sim, last_ids, y_new - pitch):
                if self._fill_estimate(sim, lo, hi, area, vp) >= self.target_height:
                    filling = False
                else:
                    pts = lattice_layer(lo, hi, y_new, d, pitch, self.jitter, rng)
                    vel = np.zeros_like(pts)
                    vel[:, 1] = -self.inlet_speed
                    last_ids = sim.add_particles(pts, r, self.density, vel,
                                                 material=self._materials(mix, len(pts)))
            sim.step(max(1, int(chunk_time / sim.dt)))
            if progress is not None:
                progress(sim, filling)
            if not filling and np.max(np.linalg.norm(sim.velocities, axis=1)) < self.rest_speed:
                return
        raise RuntimeError(f"RainFill: bed not at rest after max_time = {self.max_time} s "
                           f"({sim.n_particles} particles); raise max_time or rest_speed")

    def _materials(self, rng, n: int):
        """Materials of a layer of n: drawn with the number fractions (None: the first)."""
        if len(self.materials) < 2:
            return self.materials[0] if self.materials else None
        p = np.asarray(self.fractions, float)
        return [self.materials[k] for k in rng.choice(len(self.materials), n, p=p / p.sum())]

    @staticmethod
    def _layer_clear(sim: Simulation, last_ids, y_below: float) -> bool:
        if last_ids is None:
            return True
        rows = np.searchsorted(sim.ids, last_ids)
        return bool(np.max(sim.positions[rows, 1]) < y_below)

    def _fill_estimate(self, sim: Simulation, lo, hi, area: float, vp: float) -> float:
        """Height the bed would have if everything still falling had settled."""
        if sim.n_particles == 0:
            return 0.0
        speed = np.linalg.norm(sim.velocities, axis=1)
        settled = speed < self.settled_speed
        if settled.sum() < 4 * area / self.diameter ** 2:  # under ~4 layers: no estimate
            return 0.0
        try:
            h = bed_surface_height(sim.positions[settled], sim.radii[settled], lo, hi,
                                   column=self.diameter)
        except ValueError:
            return 0.0
        phi = settled.sum() * vp / (area * h)
        return h + (~settled).sum() * vp / (area * phi)
