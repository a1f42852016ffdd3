"""Energy and momentum in elastic (e = 1), frictionless systems, and integrator order.

Energy bound: free flight under gravity is integrated exactly by velocity Verlet, so
energy changes only in contacts. For one linear contact (a harmonic half-period
entered at an arbitrary phase of the step), the relative change of the pair's
energy is at most eta_max, which we compute here with an independent 1-D Verlet model
over 400 entry phases at the test's dt. A run with N_c contacts of duration >= t_c can
therefore drift by at most N_c * eta_max * E_ref, with N_c <= (contact-steps) dt / t_c
and E_ref the system's energy above its lowest state (a bound for any collision's
relative kinetic energy). That bound is loose (here 3.9 E_ref over ~7,900
collisions); the drift seen is far below it, errors of either sign cancelling: 6.5e-4
E_ref (measured), checked at 5e-3 E_ref, which leaves room for another build's
round-off to change which collisions happen in this chaotic gas.
"""

import numpy as np
import pytest

from tests.support.dem import DENSITY, MASS, RADIUS, make_sim


def verlet_collision_error(dt_over_tc: float, phases: int = 400) -> float:
    """Largest |dE|/E of one undamped linear contact integrated by velocity Verlet."""
    w = np.pi  # t_c = pi / w = 1
    dt = dt_over_tc
    worst = 0.0
    for phase in (np.arange(phases) + 0.5) / phases:
        x, v = phase * dt, -1.0  # overlap = -x; starts `phase` steps from contact
        f = w * w * max(-x, 0.0)
        while x < 2 * dt or v < 0:
            v += 0.5 * dt * f
            x += dt * v
            f = w * w * max(-x, 0.0)
            v += 0.5 * dt * f
        worst = max(worst, abs(0.5 * v * v + 0.5 * w * w * max(-x, 0) ** 2 - 0.5))
    return worst / 0.5


def test_energy_drift_elastic_box():
    rng = np.random.default_rng(4)
    sim = make_sim(restitution=1.0, friction=0.0, gravity=(0.0, -9.81, 0.0))
    L = 0.05
    sim.add_box((0, 0, 0), (L, L, L))
    g = (np.arange(4) + 0.5) * L / 4
    x = np.array([(a, b, c) for a in g for b in g for c in g])
    sim.add_particles(x, RADIUS, DENSITY, rng.normal(0, 0.5, x.shape))
    sim.step(0)
    tc = sim.contact_time()
    e0 = sim.kinetic_energy() + sim.potential_energy() + sim.contact_energy()
    e_ref = e0 - len(x) * MASS * 9.81 * RADIUS  # energy above everything at rest on the floor
    contact_steps = 0

    def count(s):
        nonlocal contact_steps
        contact_steps += s.n_contacts

    sim.run(1e5 * sim.dt, count, every=1)
    assert sim.steps == 100000
    e1 = sim.kinetic_energy() + sim.potential_energy() + sim.contact_energy()
    n_collisions = contact_steps * sim.dt / tc
    eta = verlet_collision_error(sim.dt / tc)
    bound = n_collisions * eta * e_ref
    assert n_collisions > 100  # the test exercised contacts
    assert abs(e1 - e0) < bound
    assert abs(e1 - e0) < 5e-3 * e_ref  # and in practice far below the worst case


def test_momentum_conserved_in_collisions():
    """Pair forces are equal and opposite, so total momentum is conserved to round-off
    (no walls, no gravity), with damping and friction on: measured 4e-16 of the sum
    of |m v| over ~1,100 contact-steps; bound 1e-13."""
    rng = np.random.default_rng(5)
    sim = make_sim(restitution=0.5, friction=0.5, overlap_limit=0.0)  # random, overlapping
    x = rng.uniform(0, 0.03, (60, 3))
    sim.add_particles(x, RADIUS, DENSITY, rng.normal(0, 0.3, x.shape))
    p0 = sim.masses @ sim.velocities
    scale = sim.masses @ np.linalg.norm(sim.velocities, axis=1)
    contact_steps = 0

    def count(s):
        nonlocal contact_steps
        contact_steps += s.n_contacts

    sim.run(0.05, count, every=1)
    assert contact_steps > 500 and sim.steps > 1000  # the spheres did collide
    p1 = sim.masses @ sim.velocities
    assert np.abs(p1 - p0).max() < 1e-13 * scale


def test_velocity_verlet_is_second_order():
    """A sphere resting on the floor under gravity, released 1.5 x its static overlap
    deep, oscillates harmonically without leaving contact (e = 1): y(t) = y_eq -
    A cos(w t), w = sqrt(k/m). Halving dt must cut the error at t = 3.25 periods (where
    the O(dt^2) phase error shows fully in y) by 4: order 2. The ratios measured are
4 to within 0.2 % (the O(dt^4) remainder); checked at 2 %."""
    k, g = 1.0e4, 9.81
    w = np.sqrt(k / MASS)
    y_eq = RADIUS - MASS * g / k
    amp = 0.5 * MASS * g / k
    period = 2 * np.pi / w
    errors = []
    for n in (40, 80, 160):
        sim = make_sim(restitution=1.0, gravity=(0, -g, 0), dt=period / n)
        sim.add_plane((0, 0, 0), (0, 1, 0))
        sim.add_particles([[0, y_eq - amp, 0]], RADIUS, DENSITY)
        sim.step(int(3.25 * n))
        errors.append(abs(sim.positions[0, 1] - (y_eq - amp * np.cos(w * sim.time))))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert ratios == pytest.approx([4.0, 4.0], rel=0.02)
