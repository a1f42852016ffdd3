"""The paper's analytic falling-particle test (Eq. 29-32), one-way coupling.

A sphere falls from rest through quiescent gas (eps = 1 at the particle, as in the
paper's derivation) under gravity and Di Felice drag: dv/dt = -g + F_d(-v)/m.
Reference: that ODE integrated by classical RK4 at dt = 1e-4 s (error ~1e-12) with the
drag computed independently (test_drag.by_hand). The DEM's velocity Verlet evaluates
the drag at the half-kicked velocity, a first-order error ~ dt / tau_p ~ 1e-5 here, so
1e-4 relative is the check. A coarse grain of d_c = 3 d_f with drag_scale 3 obeys the
same equation (Eq. 32 = Eq. 30): identical velocities, 1e-8 relative.
"""

import numpy as np
import pytest

from dem_core import ContactLaw, Simulation
from test_drag import RHO, by_hand

RHO_P, D_F, G, DT, T_END = 1000.0, 0.002, 9.81, 3e-6, 0.6


def ode_velocity(times):
    m = RHO_P * np.pi / 6 * D_F ** 3

    def rhs(v):
        return -G + (by_hand("di_felice", -v, 1.0, D_F) / m if v < 0 else 0.0)

    h, v, t, out = 1e-4, 0.0, 0.0, []
    for target in times:
        while t < target - 1e-12:
            step = min(h, target - t)
            k1 = rhs(v)
            k2 = rhs(v + 0.5 * step * k1)
            k3 = rhs(v + 0.5 * step * k2)
            k4 = rhs(v + step * k3)
            v += step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += step
        out.append(v)
    return np.array(out)


def dem_velocity(diameter, scale, times):
    sim = Simulation(ContactLaw(friction=0.0), gravity=(0, -G, 0), dt=DT)
    sim.add_particles([[0.0, 0.0, 0.0]], 0.5 * diameter, RHO_P)
    sim.enable_gas("di_felice", density=RHO, viscosity=1.8e-5)
    sim.drag_scale[:] = scale
    out = []
    for t in times:
        sim.step(int(round(t / DT)) - sim.steps)
        out.append(sim.velocities[0, 1])
    assert sim.gas_force[0, 1] > 0  # drag opposes the fall
    return np.array(out)


def test_fine_and_coarse_fall_as_the_ode():
    times = np.linspace(0.02, T_END, 30)
    ref = ode_velocity(times)
    fine = dem_velocity(D_F, 1.0, times)
    coarse = dem_velocity(3 * D_F, 3.0, times)
    assert np.abs(fine - ref).max() <= 1e-4 * np.abs(ref).max()
    assert np.allclose(fine, ref, rtol=1e-4)
    assert np.allclose(coarse, fine, rtol=1e-8, atol=0)
    assert abs(ref[-1]) > 3.0  # well into the drag-dominated regime
