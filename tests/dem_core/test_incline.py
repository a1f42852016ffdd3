"""A sphere on an incline (gravity tilted by theta against the plane y = 0).

Reference: a solid sphere (I = 2/5 m r^2) rolls without slip with a = 5/7 g sin(theta)
when tan(theta) < 7/2 mu, and slides with a = g (sin(theta) - mu cos(theta)) above.
With rotation switched off it is a block: it slides with that same acceleration as
soon as tan(theta) > mu (20 degrees here, where the rolling sphere rolls) and stays
put below (10 degrees), never spinning. The acceleration is the slope of a
least-squares line through v(t) after the first 0.05 s (the tangential spring's
start-up transient). Velocity Verlet integrates a constant acceleration exactly, so
once that transient has decayed the slope is the analytic one to round-off
(measured: 6e-15 rolling, 4e-13 and 5e-13 sliding; rolling v = -w r to 2e-16);
bounds 1e-9. Held below the friction angle, the block rests where its tangential
spring k_t carries the weight's component along the plane: displaced by
m g sin(theta) / k_t (5 degrees, so that the start-up overshoot stays below mu N and
nothing slips), for the default k_t = k_n and for k_t = k_n / 4: measured 1e-15
relative after 0.3 s (the spring's oscillation is damped out in ms); bound 1e-9.
"""

import numpy as np
import pytest

from tests.support.dem import DENSITY, MASS, RADIUS, make_sim

G, MU = 9.81, 0.3


def measured_acceleration(theta, rotation=True):
    g = G * np.array([np.sin(theta), -np.cos(theta), 0.0])
    sim = make_sim(restitution=0.5, friction=MU, gravity=g, rotation=rotation)
    sim.add_plane((0, 0, 0), (0, 1, 0))
    overlap = MASS * G * np.cos(theta) / 1.0e4  # start at the static overlap
    sim.add_particles([[0, RADIUS - overlap, 0]], RADIUS, DENSITY)
    t, v, w = [], [], []

    def sample(s):
        t.append(s.time)
        v.append(s.velocities[0, 0])
        w.append(s.angular_velocities[0, 2])

    sim.run(0.3, sample, every=50)
    t, v, w = map(np.array, (t, v, w))
    late = t > 0.05
    return np.polyfit(t[late], v[late], 1)[0], v[-1], w[-1]


def test_rolls_without_slip_below_threshold():
    theta = np.radians(20.0)
    assert np.tan(theta) < 3.5 * MU
    a, v, w = measured_acceleration(theta)
    assert a == pytest.approx(5.0 / 7.0 * G * np.sin(theta), rel=1e-9)
    assert -w * RADIUS == pytest.approx(v, rel=1e-9)  # rolling: v = -w r (w about z)


def test_slides_above_threshold():
    theta = np.radians(55.0)
    assert np.tan(theta) > 3.5 * MU
    a, v, w = measured_acceleration(theta)
    assert a == pytest.approx(G * (np.sin(theta) - MU * np.cos(theta)), rel=1e-9)
    assert -w * RADIUS < 0.9 * v  # slipping (measured: w r = 0.66 v)


def test_without_rotation_it_slides_like_a_block():
    theta = np.radians(20.0)
    assert MU < np.tan(theta) < 3.5 * MU  # a rolling sphere would roll here
    a, v, w = measured_acceleration(theta, rotation=False)
    assert a == pytest.approx(G * (np.sin(theta) - MU * np.cos(theta)), rel=1e-9)
    assert w == 0.0


def test_without_rotation_it_stays_put_below_the_friction_angle():
    theta = np.radians(10.0)
    assert np.tan(theta) < MU
    a, v, w = measured_acceleration(theta, rotation=False)
    # held by the tangential spring, at rest: measured 6e-21 m/s, against the 0.51 m/s
    # it would reach sliding freely for 0.3 s; bound 1e-12 m/s
    assert abs(v) < 1e-12
    assert w == 0.0


@pytest.mark.parametrize("kt", [1.0e4, 2.5e3])
def test_block_below_the_friction_angle_rests_on_its_tangential_spring(kt):
    theta = np.radians(5.0)
    g = G * np.array([np.sin(theta), -np.cos(theta), 0.0])
    sim = make_sim(restitution=0.5, friction=MU, gravity=g, rotation=False,
                   tangential_stiffness=kt)
    sim.add_plane((0, 0, 0), (0, 1, 0))
    overlap = MASS * G * np.cos(theta) / 1.0e4
    sim.add_particles([[0, RADIUS - overlap, 0]], RADIUS, DENSITY)
    sim.run(0.3)
    assert sim.positions[0, 0] == pytest.approx(MASS * G * np.sin(theta) / kt, rel=1e-9)
    assert abs(sim.velocities[0, 0]) < 1e-12
