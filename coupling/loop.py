"""The coupled time loop: DEM sub-cycles inside each gas step.

One coupled step of length dt_gas = n_c dt_DEM: the DEM advances n_c steps with the
gas state held from the last exchange, the particles' solid fraction and drag are
deposited at the gas nodes, the gas advances dt_gas with the drag implicit, and the
gas state is interpolated back at the particles. The choice of dt_gas and of holding
the gas forces over it is coupling.policy's.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np
from mpi4py import MPI

from coupling.exchange import GasParticleExchange
from coupling.policy import TAU_FRACTION, cell_size_problem, coupling_interval_for
from dem_core import Simulation
from dem_core import state as dem_state
from dem_core.parallel import DistributedSimulation
from fem_gas.solver import GasSolver

@dataclass
class LoopTiming:
    """Wall time of the coupled steps so far, by phase [s]."""

    dem_s: float = 0.0
    exchange_s: float = 0.0
    gas_s: float = 0.0
    particle_steps: int = 0


class CouplingWarning(UserWarning):
    """The coupling interval is long against the particles' drag response time."""


class CouplingError(RuntimeError):
    """A coupled step produced a state that must not be passed on (NaN/inf, lost
    particles); the message names the step, the quantity and the likely cause."""


def check_cells_hold_contacts(sim: Simulation, gas: GasSolver,
                              filter_length: float | None) -> None:
    """Gas cells that can carry the particles with this deposition (coupling.policy.
    cell_size_problem; docs/theory/exchange.md)."""
    d_max = gas.mesh.comm.allreduce(2.0 * float(sim.radii.max(initial=0.0)), op=MPI.MAX)
    problem = cell_size_problem(gas.gas_mesh.smallest_edge(), d_max, sim.skin, filter_length)
    if problem:
        raise ValueError(problem)


class CoupledSimulation:
    """A DEM simulation and a gas solver advanced together.

    sim: the particles (gas forces are enabled here if they are not yet);
    gas: an equal-order GasSolver on the gas mesh (which must hold every particle);
    gas_dt: the gas time step [s], rounded to n_c whole DEM steps (default 2 ms);
    filter_length: smoothing of the solid fraction (coupling.smoothing), None for the
        particle-centroid method.
    exits: optional test positions (n, 3) -> bool mask of the particles that have
        left through an outlet; they are removed after each DEM sub-cycle and counted
        in `left` (inserted = present + left is checked every step). Without it, a
        particle outside the gas mesh stops the run.
    restart: a state from capture_state(); `sim` then holds the scene's walls only
        (no particles) and the run continues bit for bit where that state was taken.
    Between steps everything is reachable: sim's numpy arrays, gas.u / gas.p /
    gas.eps / gas.beta as dolfinx Functions, exchange for the operators.
    """

    def __init__(self, sim: Simulation, gas: GasSolver, *, gas_dt: float | None = None,
                 filter_length: float | None = None, drag: str = "di_felice",
                 exits: Callable[[np.ndarray], np.ndarray] | None = None,
                 restart: dict | None = None) -> None:
        self.comm: MPI.Comm = gas.mesh.comm
        if gas.dim != 3:
            raise ValueError(f"the gas mesh is {gas.dim}D but the particles move in 3D: "
                             f"couple them with a 3D gas mesh (2D meshes are for gas-only "
                             f"runs of fem_gas.GasSolver)")
        self.distributed = isinstance(sim, DistributedSimulation)
        if self.comm.size > 1 and not (self.distributed and sim.comm.size == self.comm.size):
            raise ValueError(
                f"the gas runs on {self.comm.size} MPI ranks: the particles must be a "
                f"dem_core.parallel.DistributedSimulation on the gas mesh's partition "
                f"(coupling.partition.MeshPartition), not a serial Simulation")
        if not sim.gas_enabled:
            sim.enable_gas(drag, gas.props.density, gas.props.viscosity)
        if restart is not None:
            dem_state.restore(sim, restart)
        sim.step(0)  # fixes the DEM time step (t_c / 20 by default)
        check_cells_hold_contacts(sim, gas, filter_length)
        self.sim, self.gas = sim, gas
        self.coupling_interval = coupling_interval_for(sim.dt, gas_dt)
        self.exits = exits
        self.steps = 0
        self.inserted, self.left = self._count(), 0
        self.timing = LoopTiming()
        self._warned = False
        if self.distributed:
            sim.redistribute()  # every particle in a cell of its rank
        self.exchange = GasParticleExchange(sim, gas, filter_length)
        if restart is not None:
            gas.restore_state(restart)
            self.exchange.cells[:] = restart["coupling_cells"]
            self.exchange.drag_coefficient = restart["coupling_drag"].copy()
            self.steps, self.inserted, self.left = (int(v) for v in restart["coupling_counts"])
            return
        # the gas starts from the particles' packing and its own initial velocity
        self.exchange.to_gas()
        self.exchange.to_particles()

    def capture_state(self) -> dict[str, np.ndarray]:
        """Everything the run needs to continue bit for bit (particles with contact
        history and forces, gas fields, counters); see dem_core.state. Taking it makes
        this run rebuild its neighbour list and LU at the next step, as a run restarted
        from it will."""
        state = dem_state.capture(self.sim)
        state.update(self.gas.capture_state())
        state.update(coupling_cells=self.exchange.cells.copy(),
                     coupling_drag=self.exchange.drag_coefficient.copy(),
                     coupling_counts=np.array([self.steps, self.inserted, self.left]))
        return state

    @property
    def gas_dt(self) -> float:
        return self.coupling_interval * self.sim.dt

    @property
    def time(self) -> float:
        return self.sim.time

    def step(self, n: int = 1) -> None:
        """Advance n coupled steps (n x gas_dt)."""
        if n < 0:
            raise ValueError(f"step count must be >= 0, got {n}")
        clock, t = self.timing, time.perf_counter
        for _ in range(n):
            t0 = t()
            self.sim.step(self.coupling_interval)
            self._check_finite("particle", self.sim.positions, self.sim.velocities)
            self._remove_exits()
            if self.distributed:  # particles to the ranks owning their cells
                self.sim.redistribute()
                self.exchange.cells = self.sim.cells
            t1 = t()
            self.exchange.to_gas()  # GasSolver.set_fields refuses NaN/inf fields itself
            self._check_response_time()
            t2 = t()
            self.gas.step(self.gas_dt)
            self._check_finite("gas", self.gas.u.x.array, self.gas.p.x.array)
            t3 = t()
            self.exchange.to_particles()
            t4 = t()
            self.steps += 1
            clock.dem_s += t1 - t0
            clock.exchange_s += t2 - t1 + t4 - t3
            clock.gas_s += t3 - t2
            clock.particle_steps += self.coupling_interval * self._present

    def _count(self) -> int:
        """Particles present on all ranks."""
        return self.comm.allreduce(self.sim.n_particles, op=MPI.SUM)

    def _remove_exits(self) -> None:
        sim = self.sim
        gone = 0
        if self.exits is not None:
            mask = np.asarray(self.exits(sim.positions), dtype=bool)
            if mask.any():
                self.exchange.forget(mask)
                gone = sim.remove_particles(mask)
        self.left += self.comm.allreduce(gone, op=MPI.SUM)
        self._present = self._count()
        if self.inserted != self._present + self.left:
            raise CouplingError(f"step {self.steps + 1}: {self.inserted} particles inserted, "
                                f"{self._present} present and {self.left} left: "
                                f"{self.inserted - self._present - self.left} lost")

    def _check_finite(self, what: str, *arrays: np.ndarray) -> None:
        count = self.comm.allreduce(sum(int((~np.isfinite(a)).sum()) for a in arrays),
                                    op=MPI.SUM)
        if not count:
            return
        causes = {"particle": "a DEM time step too long for the contacts or the drag "
                              "(raise contact.dt_fraction, or lower gas_dt)",
                  "gas": "a gas step too long for the flow (gas CFL) or a solid "
                         "fraction near 1 in a cell"}
        raise CouplingError(f"coupled step {self.steps + 1} (t = {self.time:.6g} s): "
                            f"{count} NaN/inf values in the {what} state; stopped before "
                            f"passing them on. Likely cause: {causes[what]}")

    def run(self, duration: float, callback=None) -> None:
        """Advance by `duration` seconds (whole gas steps), calling callback(self)
        after each step; a callback returning True stops the run."""
        for _ in range(int(round(duration / self.gas_dt))):
            self.step()
            if callback is not None and callback(self) is True:
                break

    def response_times(self) -> np.ndarray:
        """Drag response time m_p / K_p of each particle at the last exchange [s]
        (inf where there is no relative velocity)."""
        k = self.exchange.drag_coefficient
        return np.divide(self.sim.masses, k, out=np.full(len(k), np.inf), where=k > 0)

    def _check_response_time(self) -> None:
        tau = float(self.response_times().min(initial=np.inf))
        tau = self.gas.mesh.comm.allreduce(tau, op=MPI.MIN)
        if tau < self.sim.dt:  # each DEM step applies the drag explicitly
            raise CouplingError(f"coupled step {self.steps + 1}: the DEM step {self.sim.dt:.3g} s "
                                f"exceeds the shortest drag response time {tau:.3g} s, so the "
                                f"particles' drag is unstable; use a DEM step below it "
                                f"(a larger contact.dt_fraction)")
        if not self._warned and tau < self.gas_dt:
            self._warned = True
            warnings.warn(f"gas_dt = {self.gas_dt:.3g} s exceeds the shortest particle drag "
                          f"response time {tau:.3g} s: the coupling is unstable in a bed "
                          f"beyond ~1.3 tau_p (module docstring); use gas_dt <= "
                          f"{TAU_FRACTION * tau:.2g} s", CouplingWarning, stacklevel=3)
