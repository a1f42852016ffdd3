"""The paper's analytic falling-particle test (Eq. 29-32), one-way coupling, as
demos/falling_particle.py computes it.

A sphere falls from rest through quiescent gas (eps = 1 at the particle, as in the
paper's derivation) under gravity and Di Felice drag: dv/dt = -g + F_d(-v)/m.
Reference: that ODE integrated by classical RK4 at dt = 1e-4 s (error ~1e-12) with the
demo's own closed-form drag (independent of the C++ core), cross-checked here against
test_drag.by_hand. The DEM's velocity Verlet evaluates the drag at the half-kicked
velocity, a first-order error ~ dt / tau_p ~ 1e-5 here, so 1e-4 relative is the
check. A coarse grain of d_c = 3 d_f with drag_scale 3 obeys the same equation
(Eq. 32 = Eq. 30): identical velocities, 1e-8 relative.
"""

import numpy as np
import pytest

from test_drag import ETA, RHO, by_hand


def test_demo_drag_is_di_felice_at_eps_1(falling_demo):
    m = falling_demo.RHO_P * np.pi / 6 * falling_demo.D_F ** 3
    assert (falling_demo.GAS.density, falling_demo.GAS.viscosity) == (RHO, ETA)
    for speed in (0.1, 1.0, 5.0):
        by_law = by_hand("di_felice", speed, 1.0, falling_demo.D_F) / m
        assert falling_demo.drag_acceleration(speed) == pytest.approx(by_law, rel=1e-12)


def test_fine_and_coarse_fall_as_the_ode(falling_demo):
    times = np.linspace(0.02, 0.6, 30)
    ref = falling_demo.ode_velocity(times)
    fine = falling_demo.dem_velocity(1.0, times)
    coarse = falling_demo.dem_velocity(3.0, times)
    assert np.abs(fine - ref).max() <= 1e-4 * np.abs(ref).max()
    assert np.allclose(fine, ref, rtol=1e-4)
    assert np.allclose(coarse, fine, rtol=1e-8, atol=0)
    assert abs(ref[-1]) > 3.0  # well into the drag-dominated regime
