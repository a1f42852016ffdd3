"""One exchange between the particles and the gas (docs/theory/exchange.md):

  locate particles -> deposit solid fraction and momentum exchange -> (gas solve) ->
  interpolate u, eps and grad p back to the particles.

The drag is split as the gas solver wants it. Each particle's drag is written
F_p = K_p (u_p - v_p), with K_p = |F_p| / |u_r| from the DEM's own drag law
(coarse grain included) at the gas state interpolated at its current position, and
u_p the gas velocity it sees there. With the P1 shape functions N_a the nodal sums
D_a = sum_p K_p N_a(x_p) and m_a = sum_p K_p v_p N_a(x_p) give beta_a = D_a / V_a
(V_a = int N_a, by vertex quadrature) and v_s,a = m_a / int(beta N_a), the integral
on the measure of the solver's drag term (fem_gas.forms.drag_measure). The gas
receives int beta (u - v_s), u = j / eps, and the particles sum_p K_p (u_p - v_p);
the second terms agree, int beta v_s = sum_a v_s,a int(beta N_a) = sum_p K_p v_p,
and the first agree when the particles see

    u_p = sum_a N_a(x_p) ubar_a,   ubar_a = int(N_a u) / V_a,

the gas velocity averaged over each node's cells (one assembly per exchange), since
then sum_p K_p u_p = sum_a D_a ubar_a = int beta u. Momentum is conserved to
round-off (drag_on_gas / drag_on_particles check it).
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from coupling.locate import ParticleLocator
from coupling.operators import FieldOperators, assembled
from dem_core import Simulation
from fem_gas.forms import drag_measure
from fem_gas.solver import GasSolver


class GasParticleExchange:
    """Exchange operators between one DEM simulation (gas forces enabled) and one gas
    solver whose given fields (eps, beta, v_s) are P1: equal order, or Taylor-Hood
    with field_degree=1. filter_length: see coupling.smoothing (None:
    particle-centroid solid fraction)."""

    def __init__(self, sim: Simulation, gas: GasSolver,
                 filter_length: float | None = None) -> None:
        if gas.E.element.basix_element.degree != 1:
            raise ValueError("the exchange needs the gas fields in P1: GasSolver(..., "
                             "field_degree=1) (the default of equal order)")
        self.sim, self.gas = sim, gas
        self.locator = ParticleLocator(gas.gas_mesh)
        self.ops = FieldOperators(self.locator, filter_length)
        self.cells = self.locator.initial_cells(sim.positions)
        self._check_inside()
        sim.on_reorder(self._reorder)
        self._vs = fem.Function(gas.S)
        self.drag_coefficient = np.zeros(sim.n_particles)  # K_p of the last to_gas
        dx = drag_measure(gas.discretisation, gas.mesh)
        u = gas.interstitial
        self._gas_drag = [fem.form((gas.beta * (u - gas.solid_velocity))[i] * dx)
                          for i in range(3)]
        # the weights int beta N_a and the moments of ubar (the module docstring)
        self._drag_weight = fem.form(gas.beta * ufl.TestFunction(gas.E) * dx)
        self._u_moments = fem.form(ufl.inner(u, ufl.TestFunction(gas.S)) * dx)
        self._seen = fem.Function(gas.S, name="u_seen")

    def _check_inside(self) -> None:
        outside = np.flatnonzero(self.cells < 0)
        if self.gas.mesh.comm.allreduce(len(outside), op=MPI.SUM) and not len(outside):
            raise ValueError("particles on another rank lie outside the gas mesh")
        if len(outside):
            first = outside[0]
            raise ValueError(
                f"{len(outside)} particles lie outside the gas mesh, e.g. id "
                f"{int(self.sim.ids[first])} at {np.round(self.sim.positions[first], 6).tolist()}; "
                f"particles must start inside it (and leave only through an outlet that "
                f"removes them)")

    def forget(self, rows: np.ndarray) -> None:
        """Drop the per-particle data of particles about to be removed (bool mask)."""
        keep = ~np.asarray(rows, dtype=bool)
        self.cells = self.cells[keep]
        self.drag_coefficient = self.drag_coefficient[keep]

    def _reorder(self, order: np.ndarray) -> None:
        """The particles' rows were sorted (dem_core.spatial_order): follow them."""
        self.cells = self.cells[order]
        self.drag_coefficient = self.drag_coefficient[order]

    def to_gas(self) -> None:
        """Locate the particles, read the gas state at their new positions, and
        deposit eps, beta and v_s into the gas solver's fields."""
        sim, ops = self.sim, self.ops
        if self.gas.mesh.comm.allreduce(sim.n_particles, op=MPI.SUM) == 0:
            # all gone (an open outlet): clear gas
            self.drag_coefficient = np.zeros(0)
            self._vs.x.array[:] = 0.0
            self.gas.set_fields(eps=1.0, beta=0.0, solid_velocity=self._vs)
            return
        self.locator.track(sim.positions, self.cells)
        self._check_inside()
        self._interpolate_gas_state()
        phi = ops.solid_fraction(sim.positions, sim.radii, self.cells)
        k = self.drag_coefficient = self.drag_coefficients()
        # a particle on a cell face can get shape functions of -1e-17: clip that
        summed = ops.spread(np.maximum(ops.deposit(sim.positions, self.cells, k), 0.0))
        momentum = ops.spread(ops.deposit(sim.positions, self.cells,
                                          k[:, None] * sim.velocities))
        self.gas.set_fields(eps=1.0 - phi.x.array, beta=summed / ops.nodal_volume)
        weight = assembled(self._drag_weight, self.gas.E)
        vs = np.divide(momentum, weight[:, None], out=np.zeros_like(momentum),
                       where=weight[:, None] > 0)
        self._vs.x.array[:] = vs.ravel()
        self.gas.set_fields(solid_velocity=self._vs)

    def seen_velocity(self) -> fem.Function:
        """The P1 gas velocity the particles see: ubar, with a filter F the filtered
        ubar (F is symmetric: sum_p K_p u_p is then D . F(V ubar) = F(D) . V ubar =
        int beta u)."""
        ops = self.ops
        moments = assembled(self._u_moments, self.gas.S)
        self._seen.x.array[:] = (ops.spread(moments) / ops.nodal_volume[:, None]).ravel()
        return self._seen

    def to_particles(self) -> None:
        """Interpolate u, eps and grad p of the gas at the particle centres; the
        particles' gas forces follow."""
        self._interpolate_gas_state()

    def _interpolate_gas_state(self) -> None:
        sim, ops, gas = self.sim, self.ops, self.gas
        gas.j.x.scatter_forward()
        gas.p.x.scatter_forward()
        sim.gas_velocity[:] = ops.interpolate(self.seen_velocity(), sim.positions, self.cells)
        sim.gas_fraction[:] = ops.interpolate(gas.eps, sim.positions, self.cells)
        if sim.pressure_gradient_force:  # else it stays zero, as particle_drag() needs
            sim.pressure_gradient[:] = ops.gradient(gas.p, sim.positions, self.cells)
        sim.refresh_gas_forces()

    def drag_coefficients(self) -> np.ndarray:
        """K_p = |F_drag| / |u_r| of each particle at its current gas state."""
        sim = self.sim
        drag = self.particle_drag()
        ur = np.linalg.norm(sim.gas_velocity - sim.velocities, axis=1)
        return np.divide(np.linalg.norm(drag, axis=1), ur, out=np.zeros(len(ur)), where=ur > 0)

    def particle_drag(self) -> np.ndarray:
        """The drag part of each particle's gas force (without -V grad p), (n, 3)."""
        sim = self.sim
        volume = sim.radii ** 3 * (4.0 / 3.0 * np.pi)
        return sim.gas_force + volume[:, None] * sim.pressure_gradient

    # -- momentum balance -------------------------------------------------------------
    def drag_on_gas(self) -> np.ndarray:
        """Total drag force the gas equations apply to the gas, -int beta (u - v_s) on
        the solver's drag measure, over all ranks (3,)."""
        comm = self.gas.mesh.comm
        return -np.array([comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM)
                          for f in self._gas_drag])

    def drag_on_particles(self) -> np.ndarray:
        """Total drag on the particles, with each particle's K_p of the last to_gas
        and the current gas velocity it sees: sum_p K_p (u_p - v_p), all ranks (3,)."""
        sim = self.sim
        self.gas.j.x.scatter_forward()
        u = self.ops.interpolate(self.seen_velocity(), sim.positions, self.cells)
        local = (self.drag_coefficient[:, None] * (u - sim.velocities)).sum(axis=0)
        return self.gas.mesh.comm.allreduce(local, op=MPI.SUM)
