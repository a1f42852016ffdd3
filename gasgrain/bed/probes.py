"""What a bed scene measures as it runs: the open boundaries that particles leave
through (and the mass that left), and the declared probes, sampled into probes.csv."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from mpi4py import MPI

from gasgrain.bed.geometry import VesselGeometry
from gasgrain.bed.model import BedScene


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

    def __init__(self, scene: BedScene, path: Path | None, sim, outlets: Outlets) -> None:
        self.scene, self.sim, self.outlets = scene, sim, outlets
        self.comm = getattr(sim, "comm", MPI.COMM_SELF)
        g = np.asarray(scene.vessel.gravity, float)
        self.up = -g / np.linalg.norm(g)
        self.gas_probes: dict = {}
        self.names = ["time"] + [p.name for p in scene.probes]
        self.rows: list[list[float]] = []
        self._fh = None
        if path is not None:
            self._fh = path.open("w", newline="")
            self._csv = csv.writer(self._fh)
            self._csv.writerow(self.names)
            self._fh.flush()

    def attach_gas(self, gas) -> None:
        """The gas probes, once the gas is on (before it, they read NaN)."""
        from fem_gas.measures import boundary_flux, boundary_mean

        for p in self.scene.probes:
            if p.kind == "pressure_drop":
                a, b = (boundary_mean(gas, g) for g in p.between)
                self.gas_probes[p.name] = lambda a=a, b=b: a() - b()
            elif p.kind == "gas_flow":
                self.gas_probes[p.name] = boundary_flux(gas, p.boundary)

    def sample(self, t: float) -> list[float]:
        row = [t] + [self._value(p) for p in self.scene.probes]
        self.rows.append(row)
        if self._fh is not None:
            self._csv.writerow([f"{v:.9g}" for v in row])
            self._fh.flush()
        return row

    def _value(self, probe) -> float:
        sim, total = self.sim, lambda v: self.comm.allreduce(v, op=MPI.SUM)
        if probe.kind in ("pressure_drop", "gas_flow"):
            return float(self.gas_probes[probe.name]()) if probe.name in self.gas_probes \
                else float("nan")
        if probe.kind == "outflow":
            return total(self.outlets.mass[probe.boundary])
        if probe.kind == "particles":
            return float(total(sim.n_particles))
        if probe.kind == "kinetic_energy":
            return total(float(0.5 * (sim.masses * (sim.velocities ** 2).sum(axis=1)).sum()))
        tops = np.concatenate(self.comm.allgather(sim.positions @ self.up + sim.radii))
        return float(np.percentile(tops, 98)) if len(tops) else float("nan")

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
