"""The gas-force switches of enable_gas: without the pressure-gradient force, and
with the force held between couplings.

References: F_p = -V grad p (Eq. 9) is exactly the difference between the forces with
and without it (1e-12 relative). A held force is constant between refreshes and equals
the re-evaluated drag right after one. Held over n DEM steps, the drag is explicit
Euler in steps of h = n dt on the falling particle's relaxation dv/dt = -g + F_d(-v)/m
(Eq. 30): first order, so its largest velocity error over the fall is bounded by
h / tau_p times the terminal velocity (tau_p = v_t / g, the drag response time at
terminal velocity; Euler's global error on a relaxation is ~h/(2 e tau) of the
amplitude), and halving h halves it. Measured: the errors are 0.18 of that bound,
their ratio is 2.0006 (checked 2 +- 0.02: first order), and the per-step
re-evaluated force's error is 200x smaller than at h = 200 dt (checked: 30x). The
other references are exact and checked to round-off (measured 2e-15; bound 1e-12);
after 50 steps the velocity has changed the drag by 1.4e-4 (measured), so a force
that was not re-evaluated would fail "not within 1e-6".
"""

import numpy as np
import pytest

from dem_core import ContactLaw, Simulation

D, RHO_P = 0.002, 1000.0


def particle(**options) -> Simulation:
    sim = Simulation(ContactLaw(friction=0.0), dt=2e-6)
    sim.add_particles([[0.0, 0.0, 0.0]], 0.5 * D, RHO_P)
    sim.enable_gas("di_felice", 1.2, 1.8e-5, **options)
    sim.gas_velocity[:] = [0.3, 1.5, -0.2]
    sim.gas_fraction[:] = 0.6
    sim.pressure_gradient[:] = [10.0, -4000.0, 25.0]
    sim.refresh_gas_forces()
    return sim


def test_without_the_pressure_gradient_force_only_the_drag_acts():
    with_p, without = particle(), particle(pressure_gradient=False)
    assert with_p.pressure_gradient_force and not without.pressure_gradient_force
    volume = np.pi / 6 * D ** 3
    f_p = with_p.gas_force[0] - without.gas_force[0]
    assert np.allclose(f_p, -volume * with_p.pressure_gradient[0], rtol=1e-12, atol=0)


def test_a_held_force_is_constant_until_the_next_refresh():
    held, fresh = particle(hold_forces=True), particle()
    assert held.gas_forces_held and not fresh.gas_forces_held
    f0 = held.gas_force[0].copy()
    held.step(50)
    fresh.step(50)
    assert np.array_equal(held.gas_force[0], f0)
    assert not np.allclose(fresh.gas_force[0], f0, rtol=1e-6, atol=0)  # the velocity changed
    held.refresh_gas_forces()
    again = particle()  # the re-evaluated drag at the held particle's new velocity
    again.velocities[:] = held.velocities
    again.refresh_gas_forces()
    assert np.allclose(held.gas_force[0], again.gas_force[0], rtol=1e-12, atol=0)


def test_held_drag_is_first_order_in_the_coupling_interval(falling_demo):
    dt = 3e-6
    times = np.linspace(0.06, 0.6, 10)
    ref = falling_demo.ode_velocity(times)
    v_t = falling_demo.terminal_velocity()
    tau_p = v_t / 9.81
    errors = {}
    for n in (0, 200, 400):
        v = falling_demo.dem_velocity(1.0, times, dt=dt, hold_every=n)
        errors[n] = np.abs(v - ref).max()
    for n in (200, 400):
        assert errors[n] <= n * dt / tau_p * v_t
    assert errors[400] / errors[200] == pytest.approx(2.0, abs=0.02)
    assert errors[0] < errors[200] / 30


def test_an_instability_at_a_resolved_step_points_at_the_held_forces():
    """A held drag that drives a particle into the floor trips the overlap monitor at
    dt = t_c/20: the message must not ask for the step it already has but name the
    forces, and the held gas forces among them."""
    from dem_core import InstabilityError

    sim = Simulation(ContactLaw(friction=0.0))
    sim.add_plane((0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    sim.add_particles([[0.0, 0.5 * D, 0.0]], 0.5 * D, RHO_P)
    sim.enable_gas("di_felice", 1.2, 1.8e-5, hold_forces=True)
    sim.gas_velocity[:] = [0.0, -5000.0, 0.0]  # ~20 N: a gas jet no bed would see
    sim.gas_fraction[:] = 0.6
    sim.refresh_gas_forces()
    with pytest.raises(InstabilityError) as err:
        sim.step(2000)
    message = str(err.value)
    assert "t_c/20 " in message and "use dt <=" not in message
    assert "check the forces applied: held gas forces" in message
