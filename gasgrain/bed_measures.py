"""What a fluidised-bed run samples, over all ranks: the same numbers whether the run
is serial or decomposed (each rank adds its own particles and its owned pressure
dofs; ghosts are never counted)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from mpi4py import MPI

from fem_gas.measures import boundary_mean
from gasgrain.correlations import G


class Particles(NamedTuple):
    """The particles' global figures at one instant."""

    count: int
    mean_height: float     # [m]
    weight: float          # [N]
    kinetic_energy: float  # [J]
    rise_velocity: float   # vertical velocity of their centre of mass [m/s]


class BedMeasures:
    """Pressure gradients of the bed (settled height `height`, box height `box_height`)
    and the particles' global figures. Every method is collective."""

    def __init__(self, sim, gas, height: float, box_height: float, gas_density: float) -> None:
        self.sim, self.gas, self.comm = sim, gas, gas.mesh.comm
        self.height, self.box_height = height, box_height
        self.rho_g_g = gas_density * G
        self._p_inlet, self._p_outlet = boundary_mean(gas, "inlet"), boundary_mean(gas, "outlet")
        owned = gas.Q.dofmap.index_map.size_local
        y = gas.Q.tabulate_dof_coordinates()[:owned, 1]
        self._band = np.flatnonzero((y > 0.15 * height) & (y < 0.85 * height))
        # centred on the band's middle: the normal equations lose no digits to y's offset
        self._y = y[self._band] - 0.5 * height

    def _sum(self, *values: float) -> np.ndarray:
        return self.comm.allreduce(np.array(values, dtype=float), op=MPI.SUM)

    def drop_gradient(self) -> float:
        """The bed's pressure drop per settled height less the gas column's weight
        [Pa/m]: what carries the bed (compared with Eq. 34)."""
        return float((self._p_inlet() - self._p_outlet() - self.rho_g_g * self.box_height)
                     / self.height)

    def band_gradient(self) -> float:
        """-dp/dy fitted by least squares between 15 % and 85 % of the settled height,
        less the gas column's weight [Pa/m] (the local gradient of Eq. 33)."""
        p = self.gas.p.x.array[self._band]
        n, sy, sp, syy, syp = self._sum(len(p), self._y.sum(), p.sum(), self._y @ self._y,
                                        self._y @ p)
        return float(-(n * syp - sy * sp) / (n * syy - sy * sy) - self.rho_g_g)

    def particles(self) -> Particles:
        """The figures of all particles (nan heights and velocities when none is left)."""
        sim = self.sim
        n, y_sum, mass, kinetic, momentum = self._sum(
            sim.n_particles, float(sim.positions[:, 1].sum()), float(sim.masses.sum()),
            sim.kinetic_energy(), float(sim.masses @ sim.velocities[:, 1]))
        if not n:
            return Particles(0, float("nan"), 0.0, float(kinetic), float("nan"))
        return Particles(int(n), float(y_sum / n), float(mass * G), float(kinetic),
                         float(momentum / mass))

    def vertical_wall_load(self) -> float:
        """Upward load of the particles on all walls at the last force evaluation [N]
        (each rank's wall contacts are its own particles')."""
        return float(self._sum(float(self.sim.wall_loads()[:, 1].sum()))[0])
