"""What a bed scene measures as it runs: the open boundaries that particles leave
through (and the mass that left), and the declared probes, sampled into probes.csv."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from mpi4py import MPI

from gasgrain.bed.geometry import VesselGeometry
from gasgrain.bed.model import BedScene
from gasgrain.scene_schema import SceneError


def bed_top(x: np.ndarray, r: np.ndarray, up: np.ndarray, comm) -> float:
    """The 98th percentile of the tops of the spheres (x, r) of all ranks along up."""
    tops = np.concatenate(comm.allgather(x @ up + r))
    return float(np.percentile(tops, 98)) if len(tops) else float("nan")


def check_plane_heights(scene: BedScene, geometry: VesselGeometry) -> None:
    """Every probe plane cuts the vessel (refused before any work, naming the probe)."""
    from gasgrain.bed.fill import up_of

    lo, hi = geometry.extent_along(up_of(scene))
    for k, p in enumerate(scene.probes):
        for h in p.heights:
            if not lo < h < hi:
                raise SceneError(f"probes[{k}] ({p.name}): heights = {p.heights}: a plane at "
                                 f"{h:g} m does not cut the vessel, which spans {lo:.4g} to "
                                 f"{hi:.4g} m along -gravity")


class Outlets:
    """The open boundaries: a particle whose centre has crossed one's plane has left
    through it. Called with the positions (CoupledSimulation's `exits`), it returns the
    mask of those that left and adds their mass and number to the group's tally."""

    def __init__(self, scene: BedScene, geometry: VesselGeometry, sim) -> None:
        self.sim = sim
        self.planes = {b.group: geometry.plane(b.group)[:2] for b in scene.boundaries
                       if b.particles == "open"}
        self.mass = {g: 0.0 for g in self.planes}  # this rank's, all time
        self.count = {g: 0 for g in self.planes}

    def __call__(self, x: np.ndarray) -> np.ndarray:
        gone = np.zeros(len(x), bool)
        for group, (point, normal) in self.planes.items():
            out = ((x - point) @ normal > 0.0) & ~gone
            if out.any():
                self.mass[group] += float(self.sim.masses[out].sum())
                self.count[group] += int(out.sum())
                gone |= out
        return gone

    def remove(self) -> None:
        """Remove the particles that left (a DEM-only run; a coupled one passes self
        to CoupledSimulation)."""
        if self.planes:
            gone = self(self.sim.positions)
            if gone.any():
                self.sim.remove_particles(gone)


class ProbeSeries:
    """The probes' values at each sample, appended to probes.csv (flushed per row, so
    a run stopped at any time keeps its series)."""

    def __init__(self, scene: BedScene, path: Path | None, sim, outlets: Outlets,
                 species_of_id: np.ndarray, d_max: float, rows: list | None = None,
                 bed_span: tuple[float, float] | None = None) -> None:
        """rows: the series so far (a resumed run's), written to path again; bed_span:
        the vessel's bottom and the settled bed's top along -gravity (for
        bed_fractions)."""
        self.scene, self.sim, self.outlets, self.bed_span = scene, sim, outlets, bed_span
        self.species_of_id, self.d_max = species_of_id, d_max
        self.index = {s.name: k for k, s in enumerate(scene.species)}
        self.comm = getattr(sim, "comm", MPI.COMM_SELF)
        g = np.asarray(scene.vessel.gravity, float)
        self.up = -g / np.linalg.norm(g)
        self.gas_probes: dict = {}
        self.walls_window = [0.0, 0]  # the wall loads summed for the next sample, and how many
        self._averages_walls = any(p.kind == "wall_load" for p in scene.probes)
        self.names = ["time"] + [p.name for p in scene.probes]
        self.rows: list[list[float]] = []
        self._fh = None
        if path is not None:
            self._fh = path.open("w", newline="")
            self._csv = csv.writer(self._fh)
            self._csv.writerow(self.names)
            self._fh.flush()
        for row in rows or []:
            self._append(row)

    def _append(self, row: list[float]) -> None:
        self.rows.append(row)
        if self._fh is not None:
            self._csv.writerow([f"{v:.9g}" for v in row])
            self._fh.flush()

    def attach_gas(self, gas) -> None:
        """The gas probes, once the gas is on (before it, they read NaN)."""
        from fem_gas.measures import (boundary_flux, boundary_mean, gradient_fit, layer_flux,
                                      plane_probe)

        def heights(p) -> list[float]:
            if not p.bed_fractions:
                return p.heights
            bottom, top = self.bed_span
            return [bottom + f * (top - bottom) for f in p.bed_fractions]

        for p in self.scene.probes:
            if p.kind == "pressure_gradient":
                try:
                    self.gas_probes[p.name] = gradient_fit(gas, self.up, *heights(p))
                except ValueError as e:
                    raise SceneError(f"probe {p.name!r} (pressure_gradient): {e}") from None
            elif p.kind == "pressure_drop":  # (a plane's: the area mean of p over its section)
                a, b = ((lambda s=plane_probe(gas, h * self.up, self.up): s().pressure
                         for h in heights(p)) if p.heights or p.bed_fractions
                        else (boundary_mean(gas, g) for g in p.between))
                self.gas_probes[p.name] = lambda a=a, b=b: a() - b()
            elif p.kind == "gas_flow":  # (a plane's: through its layer of cells, as conserved)
                self.gas_probes[p.name] = ((lambda f=layer_flux(gas, p.heights[0] * self.up,
                                                                self.up): f().total)
                                           if p.heights else boundary_flux(gas, p.boundary))

    def _wall_load_now(self) -> float:  # (each rank's wall contacts are its own particles')
        return self.comm.allreduce(float(self.sim.wall_loads().sum(axis=0) @ self.up),
                                   op=MPI.SUM)

    def accumulate(self) -> None:
        """The walls' load now, into the mean the next sample's wall_load probes report
        (called after each gas step of the sample_every before a sample; collective)."""
        if self._averages_walls:
            self.walls_window[0] += self._wall_load_now()
            self.walls_window[1] += 1

    def wall_load(self) -> float:
        """The mean wall load accumulated since the last sample (none: the load now)."""
        total, n = self.walls_window
        return total / n if n else self._wall_load_now()

    def sample(self, t: float) -> list[float]:
        row = [t] + [self._value(p) for p in self.scene.probes]
        self.walls_window = [0.0, 0]
        self._append(row)
        return row

    def _value(self, probe) -> float:
        sim, total = self.sim, lambda v: self.comm.allreduce(v, op=MPI.SUM)
        if probe.kind in ("pressure_drop", "pressure_gradient", "gas_flow"):
            return float(self.gas_probes[probe.name]()) if probe.name in self.gas_probes \
                else float("nan")
        if probe.kind == "outflow":
            return total(self.outlets.mass[probe.boundary])
        if probe.kind == "wall_load":
            return self.wall_load()
        keep = self._selected(probe)
        x, v, m = sim.positions[keep], sim.velocities[keep], sim.masses[keep]
        if probe.kind == "particles":
            return float(total(int(keep.sum())))
        if probe.kind == "mass":
            return total(float(m.sum()))
        if probe.kind == "kinetic_energy":  # translational and rotational (solid spheres)
            w, r = sim.angular_velocities[keep], sim.radii[keep]
            return total(float(0.5 * (m * ((v ** 2).sum(axis=1)
                                           + 0.4 * r ** 2 * (w ** 2).sum(axis=1))).sum()))
        if probe.kind == "rise_velocity":  # (their centre of mass's: their momentum / mass)
            mass = total(float(m.sum()))
            return total(float(m @ (v @ self.up))) / mass if mass else float("nan")
        if probe.kind == "mean_height":
            n = total(len(x))
            return total(float((x @ self.up).sum())) / n if n else float("nan")
        if probe.kind == "bed_height":
            return bed_top(x, sim.radii[keep], self.up, self.comm)
        target = self.index[probe.species]  # mixing_index
        is_a = self.species_of_id[sim.ids[keep]] == target
        x_all = np.concatenate(self.comm.allgather(x))
        a_all = np.concatenate(self.comm.allgather(is_a))
        return lacey_index(x_all, a_all, probe.cell or 5.0 * self.d_max)

    def _selected(self, probe) -> np.ndarray:
        """This rank's particles in the probe's species, box and radii."""
        x = self.sim.positions
        keep = np.ones(len(x), bool)
        if probe.species and probe.kind != "mixing_index":
            keep &= self.species_of_id[self.sim.ids] == self.index[probe.species]
        if probe.region_lo:
            keep &= np.all((x >= probe.region_lo) & (x <= probe.region_hi), axis=1)
        if probe.radii:
            off_axis = np.linalg.norm(x - np.outer(x @ self.up, self.up), axis=1)
            keep &= (off_axis >= probe.radii[0]) & (off_axis < probe.radii[1])
        return keep

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()


def lacey_index(x: np.ndarray, is_a: np.ndarray, cell: float, least: int = 5) -> float:
    """Lacey's mixing index of the particles `is_a` among all at x, over cubic cells of
    edge `cell` holding at least `least` particles: M = (S0 - S) / (S0 - SR), with S
    the variance of species A's number fraction between the cells, S0 = p (1 - p) that
    of the fully segregated bed and SR = S0 / n (n the cells' mean count) that of a
    random mixture. 0: segregated, 1: random (NaN: a single species, or no cell)."""
    if len(x) == 0:
        return float("nan")
    p = float(is_a.mean())
    keys = np.floor((x - x.min(axis=0)) / cell).astype(np.int64)
    _, cell_of, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    a_counts = np.bincount(cell_of.ravel(), weights=is_a.astype(float), minlength=len(counts))
    full = counts >= least
    if not full.any() or p in (0.0, 1.0):
        return float("nan")
    fractions = a_counts[full] / counts[full]
    s0, s = p * (1.0 - p), float(np.var(fractions))
    sr = s0 / float(counts[full].mean())
    return (s0 - s) / (s0 - sr)
