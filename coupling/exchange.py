"""One exchange between the particles and the gas (DESIGN.md, steps 2-5):

  locate particles -> deposit solid fraction and momentum exchange -> (gas solve) ->
  interpolate u, eps and grad p back to the particles.

The drag is split as the gas solver wants it: each particle's drag F_p = K_p u_r
(K_p = |F_p| / |u_r|, from the DEM's own drag law, coarse grain included) is deposited
as beta = sum_p K_p N_a / V_a and beta v_s = sum_p K_p v_p N_a / V_a, so the gas
feels -beta (u - v_s) implicitly in u. The particles feel the drag law evaluated with
the interpolated gas state.
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401
import numpy as np
from dolfinx import fem

from coupling.locate import ParticleLocator
from coupling.operators import FieldOperators
from dem_core import Simulation
from fem_gas.solver import GasSolver


class GasParticleExchange:
    """Exchange operators between one DEM simulation (gas forces enabled) and one gas
    solver with P1 fields (the equal-order discretisation)."""

    def __init__(self, sim: Simulation, gas: GasSolver) -> None:
        if gas.E.element.basix_element.degree != 1:
            raise ValueError("the exchange needs the gas fields in P1 "
                             "(GasSolver(discretisation='equal-order'))")
        self.sim, self.gas = sim, gas
        self.locator = ParticleLocator(gas.gas_mesh)
        self.ops = FieldOperators(self.locator)
        self.cells = self.locator.initial_cells(sim.positions)
        self._check_inside()
        self._vs = fem.Function(gas.S)

    def _check_inside(self) -> None:
        outside = int(np.sum(self.cells < 0))
        if outside:
            raise ValueError(f"{outside} particles lie outside the gas mesh")

    def to_gas(self) -> None:
        """Deposit eps, beta and v_s from the particles into the gas fields."""
        sim, ops = self.sim, self.ops
        self.locator.track(sim.positions, self.cells)
        self._check_inside()
        phi = ops.solid_fraction(sim.positions, sim.radii, self.cells)
        k = self.drag_coefficients()
        beta = ops.deposit(sim.positions, self.cells, k) / ops.nodal_volume
        momentum = ops.deposit(sim.positions, self.cells, k[:, None] * sim.velocities)
        summed = ops.deposit(sim.positions, self.cells, k)
        vs = np.divide(momentum, summed[:, None], out=np.zeros_like(momentum),
                       where=summed[:, None] > 0)
        self._vs.x.array[:] = vs.ravel()
        self.gas.set_fields(eps=1.0 - phi.x.array, beta=beta, solid_velocity=self._vs)

    def to_particles(self) -> None:
        """Interpolate u, eps and grad p of the gas at the particle centres."""
        sim, ops, gas = self.sim, self.ops, self.gas
        gas.u.x.scatter_forward()
        gas.p.x.scatter_forward()
        sim.gas_velocity[:] = ops.interpolate(gas.u, sim.positions, self.cells)
        sim.gas_fraction[:] = ops.interpolate(gas.eps, sim.positions, self.cells)
        sim.pressure_gradient[:] = ops.gradient(gas.p, sim.positions, self.cells)
        sim.invalidate()  # forces now see the new gas state

    def drag_coefficients(self) -> np.ndarray:
        """K_p = |F_drag| / |u_r| of each particle at its current gas state."""
        sim = self.sim
        sim.invalidate()
        sim.step(0)  # evaluates the forces, gas forces included, at the current state
        v_p = sim.radii ** 3 * (4.0 / 3.0 * np.pi)
        drag = sim.gas_force + v_p[:, None] * sim.pressure_gradient  # remove -V grad p
        ur = np.linalg.norm(sim.gas_velocity - sim.velocities, axis=1)
        return np.divide(np.linalg.norm(drag, axis=1), ur, out=np.zeros(len(ur)), where=ur > 0)
