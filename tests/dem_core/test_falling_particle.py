"""The paper's analytic falling-particle test (Eq. 29-32), one-way coupling, as
demos/falling_particle.py computes it.

A sphere falls from rest through quiescent gas (eps = 1 at the particle, as in the
paper's derivation) under gravity and Di Felice drag: dv/dt = -g + F_d(-v)/m.
Reference: that ODE integrated by classical RK4 at dt = 1e-4 s (error ~1e-12) with the
demo's own closed-form drag, which is checked here against Dallavalle's C_d at two
points where it is a short decimal (Re = 1: 29.4849, Re = 100: 1.2321; round-off,
1e-12) and against the core's law (the same function of the speed: round-off).
The DEM's velocity Verlet evaluates the drag at the half-kicked velocity, a
first-order error ~ dt / tau_p ~ 1e-5; over the 0.6 s fall the largest error is 5.0e-5
of the speed (measured), so the bound is 1e-4. A coarse
grain of d_c = 3 d_f with drag_scale 3 obeys the same equation (Eq. 32 = Eq. 30):
the same velocities up to round-off (measured 2e-16 relative; bound 1e-12).
"""

import numpy as np
import pytest

from dem_core.simulation import fine_drag


@pytest.mark.parametrize("re, cd", [(1.0, 29.4849), (100.0, 1.2321)])
def test_demo_drag_is_di_felice_at_eps_1(falling_demo, re, cd):
    rho_g, eta, d = falling_demo.GAS.density, falling_demo.GAS.viscosity, falling_demo.D_F
    m = falling_demo.RHO_P * np.pi / 6 * d ** 3
    speed = re * eta / (rho_g * d)
    dallavalle = 0.5 * cd * rho_g * speed ** 2 * np.pi * d ** 2 / 4 / m
    assert falling_demo.drag_acceleration(speed) == pytest.approx(dallavalle, rel=1e-12)
    core = np.linalg.norm(fine_drag("di_felice", (0, speed, 0), 1.0, d, rho_g, eta)) / m
    assert falling_demo.drag_acceleration(speed) == pytest.approx(core, rel=1e-12)


def test_fine_and_coarse_fall_as_the_ode(falling_demo):
    times = np.linspace(0.02, 0.6, 30)
    ref = falling_demo.ode_velocity(times)
    fine = falling_demo.dem_velocity(1.0, times)
    coarse = falling_demo.dem_velocity(3.0, times)
    assert np.abs(fine - ref).max() <= 1e-4 * np.abs(ref).max()
    assert np.allclose(fine, ref, rtol=1e-4, atol=0)
    assert np.allclose(coarse, fine, rtol=1e-12, atol=0)
    assert abs(ref[-1]) > 3.0  # well into the drag-dominated regime (4.3 m/s of v_t = 5.8 m/s)
