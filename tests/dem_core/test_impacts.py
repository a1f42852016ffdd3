"""Head-on impacts against the analytic linear spring-dashpot with no attraction.

Reference: for d'' + 2 b d' + w0^2 d = 0 the clamped force k d + C d' vanishes at
t_c = (pi - atan2(2 b w, w^2 - b^2)) / w (underdamped), when d' = -v0 exp(-b t_c):
the rebound is e = exp(-b t_c) exactly (Schwager & Poeschel 2007). Our damping is
chosen from that relation, so the measured rebound must equal the requested e.
Resolution: dt = t_c/1000 makes the Verlet error O(dt/t_c) = 1e-3 and the duration
count +-1 step = 1e-3 (measured: e within 0.10 %, t_c within 0.20 %, two steps), so
the bounds are 0.5 % (e) and 1 % (t_c). Momentum is conserved exactly (measured 0).
An unequal pair (2 and 3 mm, 1000 and 2500 kg/m^3, the mixture of the frozen
reference forces) rebounds with the same e: the damping uses the effective mass
m_1 m_2 / (m_1 + m_2), and so does t_c.
"""

import numpy as np
import pytest

from tests.support.dem import DENSITY, MASS, RADIUS, make_sim


GAP = 2e-6


def collide(sim, x, v):
    """Run until well after the impact; returns the time the contact carried load."""
    sim.add_particles(x, RADIUS, DENSITY, v)
    contact_steps = 0

    def count(s):
        nonlocal contact_steps
        contact_steps += s.n_contacts > 0

    sim.step(0)
    sim.run(GAP / np.max(np.abs(v)) + 3.0 * sim.contact.contact_time(MASS), count, every=1)
    return contact_steps * sim.dt


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_pair_restitution_and_duration(e):
    sim = make_sim(restitution=e)
    tc = sim.contact.contact_time(0.5 * MASS)
    sim.dt = tc / 1000.0
    v0 = 0.5
    duration = collide(sim, [[-RADIUS - GAP / 2, 0, 0], [RADIUS + GAP / 2, 0, 0]],
                       [[v0, 0, 0], [-v0, 0, 0]])
    v = sim.velocities
    measured = (v[1, 0] - v[0, 0]) / (2 * v0)
    assert measured == pytest.approx(e, rel=5e-3)
    assert duration == pytest.approx(tc, rel=1e-2)
    assert v[:, 0].sum() == pytest.approx(0.0, abs=1e-15)  # momentum


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_unequal_pair_restitution_and_duration(e):
    r, rho = np.array([0.002, 0.003]), np.array([1000.0, 2500.0])
    m = rho * 4.0 / 3.0 * np.pi * r ** 3
    sim = make_sim(restitution=e)
    tc = sim.contact.contact_time(m[0] * m[1] / (m[0] + m[1]))
    sim.dt = tc / 1000.0
    sim.add_particles([[-r[0] - GAP / 2, 0, 0], [r[1] + GAP / 2, 0, 0]], r, rho,
                      [[0.5, 0, 0], [-0.2, 0, 0]])
    contact_steps = 0

    def count(s):
        nonlocal contact_steps
        contact_steps += s.n_contacts > 0

    sim.step(0)
    sim.run(GAP / 0.7 + 3.0 * tc, count, every=1)
    v = sim.velocities[:, 0]
    assert (v[1] - v[0]) / 0.7 == pytest.approx(e, rel=5e-3)
    assert contact_steps * sim.dt == pytest.approx(tc, rel=1e-2)
    p0 = m[0] * 0.5 - m[1] * 0.2
    assert m @ v == pytest.approx(p0, abs=1e-13 * m @ [0.5, 0.2])  # momentum (3e-15)


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_wall_restitution_and_duration(e):
    sim = make_sim(restitution=e)
    sim.add_plane((0, 0, 0), (0, 1, 0))
    tc = sim.contact.contact_time(MASS)  # m_eff = m against a wall
    sim.dt = tc / 1000.0
    duration = collide(sim, [[0, RADIUS + GAP, 0]], [[0, -0.5, 0]])
    assert sim.velocities[0, 1] / 0.5 == pytest.approx(e, rel=5e-3)
    assert duration == pytest.approx(tc, rel=1e-2)


def test_default_step_restitution():
    """At the default dt = t_c/20 the rebound depends on the phase at which the
    contact starts within a step: up to 0.42 (dt/t_c)/e = 4.2 % off (benchmarks/
    contact_rebound.py); this start gives 0.19 % (measured), checked at 2 %. The
    stricter checks above isolate the law itself."""
    sim = make_sim(restitution=0.5)
    sim.add_plane((0, 0, 0), (0, 1, 0))
    collide(sim, [[0, RADIUS + GAP, 0]], [[0, -0.5, 0]])
    assert sim.dt == pytest.approx(sim.contact_time() / 20.0)
    assert sim.velocities[0, 1] / 0.5 == pytest.approx(0.5, rel=2e-2)
