"""Where a bed scene's particles start: their sizes drawn per species, then placed
on a lattice inside the vessel (or read from a CSV), before they settle."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dem_core import _core
from gasgrain.bed.geometry import VesselGeometry
from gasgrain.bed.model import BedScene
from gasgrain.bed.sizes import bounds, diameters, draw
from gasgrain.scene_schema import SceneError


@dataclass
class Particles:
    x: np.ndarray         # (n, 3) centres [m]
    d: np.ndarray         # (n,) diameters [m]
    species: np.ndarray   # (n,) index into scene.species
    history: object = None  # their contact springs, where a settled bed's file gave them


def density_of(scene: BedScene, k: int) -> float:
    s = scene.species[k]
    return s.density or next(m.density for m in scene.materials if m.name == s.material)


def initial_particles(scene: BedScene, geometry: VesselGeometry) -> Particles:
    """The particles and their starting places: for a rain fill, the sites of its
    top layer (as many as one layer holds, reused for every layer: gasgrain.bed.rain)."""
    if scene.fill.method == "file":
        return _from_file(scene, geometry)
    rng = np.random.default_rng(scene.fill.seed)
    if scene.fill.height:  # as many as reach the height at the densest packing
        d = [draw(s, n, rng) for s, n in zip(scene.species, _counts_for_height(scene, geometry))]
    else:
        d = [diameters(s, density_of(scene, k), rng) for k, s in enumerate(scene.species)]
    species = np.concatenate([np.full(len(dk), k) for k, dk in enumerate(d)])
    d = np.concatenate(d)
    order = rng.permutation(len(d))  # species mixed over the sites
    d, species = d[order], species[order]
    if scene.fill.method == "random":
        return Particles(random_places(scene, geometry, d, rng), d, species)
    sites = lattice_sites(scene, geometry, float(d.max()), rng)
    height = sites @ up_of(scene)
    if scene.fill.method == "rain":
        top = height.max()
        layer = sites[height > top - 0.5 * scene.fill.pitch * float(d.max())]
        return Particles(layer, d, species)
    if len(sites) < len(d):
        raise SceneError(f"fill: the region holds {len(sites)} lattice sites (pitch "
                         f"{scene.fill.pitch * d.max() * 1e3:.3g} mm = fill.pitch x the "
                         f"largest diameter) for {len(d)} particles; enlarge the fill region, "
                         f"lower fill.pitch (>= 1), give fewer particles or rain them in "
                         f"(fill.method = 'rain')")
    return Particles(sites[np.argsort(height, kind="stable")[:len(d)]], d, species)


#: Random placement: candidates drawn per batch, per particle still to place; a batch
#: that places fewer than this fraction of its candidates finds the region jammed.
CANDIDATES_PER_PARTICLE, JAMMED = 4, 1e-3
#: Candidates checked against each other at once.
CHUNK = 256


def _counts_for_height(scene: BedScene, geometry: VesselGeometry) -> list[int]:
    from gasgrain.bed.fill_height import VolumeBelow, counts_for_height

    up = up_of(scene)
    lo, hi = fill_region(scene, geometry)
    corners = np.array(np.meshgrid(*zip(lo, hi), indexing="ij")).reshape(3, -1).T
    d_max = max(bounds(s)[1] for s in scene.species)
    return counts_for_height(scene, VolumeBelow(geometry, up), float((corners @ up).max()),
                             scene.fill.pitch * d_max)


def fill_region(scene: BedScene, geometry: VesselGeometry) -> tuple[np.ndarray, np.ndarray]:
    """The fill region's corners, cut by the vessel's bounds."""
    f = scene.fill
    lo = np.maximum(f.region_lo, geometry.lo) if f.region_lo else geometry.lo
    hi = np.minimum(f.region_hi, geometry.hi) if f.region_hi else geometry.hi
    if not np.all(lo < hi):
        raise SceneError(f"fill region {list(f.region_lo)} .. {list(f.region_hi)} lies outside "
                         f"the vessel ({geometry.lo.round(6).tolist()} .. "
                         f"{geometry.hi.round(6).tolist()} m)")
    return lo, hi


def random_places(scene: BedScene, geometry: VesselGeometry, d: np.ndarray,
                  rng) -> np.ndarray:
    """Random sequential addition: uniform random centres in the fill region, inside
    the vessel and clear of its walls, each kept where no centre placed before lies
    within the largest diameter (so no two spheres overlap, whatever their sizes).
    Such a packing jams near a solids fraction of 0.38 of equal spheres."""
    lo, hi = fill_region(scene, geometry)
    d_max, n = float(d.max()), len(d)
    placed = np.zeros((0, 3))
    jammed = False
    while len(placed) < n and not jammed:
        drawn = CANDIDATES_PER_PARTICLE * (n - len(placed)) + 16
        x = rng.uniform(lo, hi, (drawn, 3))
        x = x[geometry.contains(x)]
        x = x[geometry.clear_of(list(geometry.groups), x, 0.5 * d_max)]
        before = len(placed)
        for start in range(0, len(x), CHUNK):  # against all placed, then the chunk itself
            c = x[start:start + CHUNK]
            if len(placed):
                c = c[~np.asarray(_core.points_near(c, placed, d_max), bool)]
            apart = np.linalg.norm(c[:, None] - c[None], axis=2) >= d_max
            kept: list[int] = []
            for k in range(len(c)):
                if apart[k, kept].all():
                    kept.append(k)
            placed = np.concatenate([placed, c[kept][:n - len(placed)]])
            if len(placed) == n:
                break
        jammed = len(placed) - before < JAMMED * drawn
    if len(placed) < n:
        raise SceneError(f"fill: random placement found room for {len(placed)} of {n} "
                         f"particles in the fill region; enlarge it, give fewer particles, "
                         f"or fill.method = 'lattice' / 'rain' (denser)")
    return placed


def up_of(scene: BedScene) -> np.ndarray:
    g = np.asarray(scene.vessel.gravity, float)
    return -g / np.linalg.norm(g)


def lattice_sites(scene: BedScene, geometry: VesselGeometry, d_max: float,
                  rng) -> np.ndarray:
    """The sites of a jittered lattice of pitch fill.pitch x d_max in the fill region
    that hold a sphere of d_max clear of every wall."""
    f = scene.fill
    lo, hi = fill_region(scene, geometry)
    pitch = f.pitch * d_max
    axes = [np.arange(a + 0.5 * pitch, b - 0.5 * pitch + 1e-12 * pitch, pitch)
            for a, b in zip(lo, hi)]
    sites = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    sites += rng.uniform(-f.jitter, f.jitter, sites.shape) * d_max
    sites = sites[geometry.contains(sites)]
    # a rain fill jitters its layers again, by as much again
    reach = (4 if f.method == "rain" else 2) * f.jitter
    sites = sites[geometry.clear_of(list(geometry.groups), sites, 0.5 * d_max * (1 + reach))]
    if not len(sites):
        raise SceneError(f"fill: no lattice site of pitch {pitch * 1e3:.3g} mm fits in the fill "
                         f"region inside the vessel; enlarge the region or use smaller particles")
    return sites


def _from_file(scene: BedScene, geometry: VesselGeometry) -> Particles:
    """The particles of fill.file (gasgrain.bed.particle_file: a CSV or a .vtp)."""
    from gasgrain.bed.particle_file import read

    path = Path(scene.fill.file)
    rows = read(path)
    names = [s.name for s in scene.species]
    species = np.zeros(len(rows.d), int)
    if rows.species is not None:  # names, or indices into [[species]]
        index = {**{str(k): k for k in range(len(names))}, **{n: k for k, n in enumerate(names)}}
        unknown = sorted({str(v) for v in rows.species if str(v) not in index})
        if unknown:
            raise SceneError(f"fill.file = {str(path)!r}: species {unknown[:3]} are not "
                             f"[[species]] names ({names}) or their indices (0 to "
                             f"{len(names) - 1})")
        species = np.array([index[str(v)] for v in rows.species])
    outside = np.flatnonzero(~geometry.contains(rows.x))
    if len(outside):
        raise SceneError(f"fill.file = {str(path)!r}: {len(outside)} centres lie outside the "
                         f"vessel, e.g. row {outside[0] + 1} at {rows.x[outside[0]].tolist()}")
    return Particles(rows.x, rows.d, species, rows.history)
