"""A rain fill to a bed height (fill.height): how many particles to draw, and when the
rain has released enough.

The vessel's volume below a height along -gravity, V(h), is integrated over its
tetrahedra (points drawn uniformly in each, weighted by its volume). During the rain the
part of the bed at rest gives its packing, phi = (its solids' volume) / V(its top);
the bed will reach V^-1(released solids' volume / phi) once what is still falling has
landed at that packing, and the rain stops releasing when that reaches the target.
The top is the bed_height probe's: the 98th percentile of the particles' tops."""

from __future__ import annotations

import math

import numpy as np
from mpi4py import MPI

from gasgrain.scene_checks import MAX_PARTICLES
from gasgrain.scene_schema import SceneError

#: Points drawn per tetrahedron for V(h): V within 0.2 % on a vessel of 1,500 cells.
POINTS_PER_TET = 16
#: The densest packing of equal spheres: the count drawn for a height never runs short.
DENSEST_PACKING = math.pi / (3 * math.sqrt(2))
#: A particle slower than this is part of the bed at rest [m/s] (the rain lands at ~1 m/s).
AT_REST_SPEED = 0.1
#: The bed at rest must hold this many layers of the rain before its packing is read,
LAYERS_BEFORE_ESTIMATE = 4
#: and until then it is taken as this, below any rain-filled packing (the rain tops the
#: bed up once its own packing is read: a bed can be added to, not taken from).
PACKING_BEFORE_ESTIMATE = 0.5
#: The rain is over once this share of what it released is at rest and the estimate asks
#: for no more.
LANDED = 0.99
#: The bed's top: this percentile of the particles' tops (the bed_height probe's).
TOP_PERCENTILE = 98


class VolumeBelow:
    """V(h) of a vessel (gasgrain.bed.geometry.VesselGeometry) along the unit vector up."""

    def __init__(self, geometry, up: np.ndarray) -> None:
        corners = geometry.points[geometry.tets]  # (m, 4, 3)
        edges = corners[:, 1:] - corners[:, :1]
        volume = np.abs(np.linalg.det(edges)) / 6.0
        rng = np.random.default_rng(7)
        bary = rng.dirichlet(np.ones(4), (len(corners), POINTS_PER_TET))  # uniform in a tet
        heights = np.einsum("tpk,tkd,d->tp", bary, corners, up).ravel()
        order = np.argsort(heights)
        self.heights = heights[order]
        self.volume = np.cumsum(np.repeat(volume / POINTS_PER_TET, POINTS_PER_TET)[order])
        self.bottom = geometry.extent_along(up)[0]

    def __call__(self, h: float) -> float:
        return float(np.interp(h, self.heights, self.volume, left=0.0))

    def height_of(self, v: float) -> float:
        return float(np.interp(v, self.volume, self.heights))


def counts_for_height(scene, volume: VolumeBelow, region_top: float,
                      pitch: float) -> list[int]:
    """How many particles of each species to draw so that a rain fill reaches
    fill.height: the species' count or mass give their shares (by number: count, or
    mass / mean particle mass), and the total fills V(height) at the densest packing.
    region_top: the fill region's highest point along -gravity, where the rain starts."""
    from gasgrain.bed.fill import density_of
    from gasgrain.bed.sizes import mean_particle_mass

    h = scene.fill.height
    lo, hi = volume.bottom + pitch, region_top - 3 * pitch
    if not lo < h < hi:
        raise SceneError(f"fill.height = {h:g} m: the vessel's bottom lies at "
                         f"{volume.bottom:.4g} m along -gravity and the rain starts below "
                         f"{region_top:.4g} m; give a height between {lo:.4g} and {hi:.4g} m "
                         f"(or raise fill.region_hi)")
    densities = [density_of(scene, k) for k in range(len(scene.species))]
    masses = [mean_particle_mass(s, rho) for s, rho in zip(scene.species, densities)]
    shares = np.array([s.count or s.mass / m for s, m in zip(scene.species, masses)], float)
    shares /= shares.sum()
    mean_volume = float(shares @ (np.array(masses) / np.array(densities)))
    total = DENSEST_PACKING * volume(h) / mean_volume
    if total > MAX_PARTICLES:
        raise SceneError(f"fill.height = {h:g} m: ~{total:.2g} particles, beyond the "
                         f"{MAX_PARTICLES:.0e} one run can hold (sizes are in m)")
    return [int(math.ceil(total * w)) for w in shares]


def still_to_release(run, released: int, layer: int, volume: VolumeBelow,
                     waited: bool) -> int | None:
    """How many more particles (after the `released` first ones) the bed needs to reach
    fill.height: its solids' volume is packing x V(height), with the packing of the bed
    at rest once that holds LAYERS_BEFORE_ESTIMATE layers of `layer` particles, and
    PACKING_BEFORE_ESTIMATE before. None: enough is out for now, but part of it is still
    falling and may change the estimate; `waited` (the wait is over) then decides with
    the estimate as it stands. Collective over run.comm."""
    sim, comm = run.sim, run.comm
    rest = np.linalg.norm(sim.velocities, axis=1) < AT_REST_SPEED
    tops = np.concatenate(comm.allgather(sim.positions[rest] @ run.up + sim.radii[rest]))
    packing = PACKING_BEFORE_ESTIMATE
    if len(tops) >= LAYERS_BEFORE_ESTIMATE * layer:
        solids_at_rest = comm.allreduce(float(np.sum(4 / 3 * math.pi * sim.radii[rest] ** 3)),
                                        op=MPI.SUM)
        packing = solids_at_rest / volume(float(np.percentile(tops, TOP_PERCENTILE)))
    solids = np.cumsum(math.pi / 6 * run.particles.d ** 3)
    need = packing * volume(run.scene.fill.height)
    more = int(np.searchsorted(solids, need, side="right")) - released
    if more > 0 or len(tops) >= LANDED * released or waited:
        return max(more, 0)
    return None
