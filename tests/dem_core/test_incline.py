"""A sphere on an incline (gravity tilted by theta against the plane y = 0).

Reference: a solid sphere (I = 2/5 m r^2) rolls without slip with a = 5/7 g sin(theta)
when tan(theta) < 7/2 mu, and slides with a = g (sin(theta) - mu cos(theta)) above.
With rotation switched off it is a block: it slides with that same acceleration as
soon as tan(theta) > mu (20 degrees here, where the rolling sphere rolls) and stays
put below (10 degrees), never spinning. The acceleration is the slope of a
least-squares line through v(t) after the first 0.05 s (the tangential spring's
start-up transient); tolerance 1 % as the issue asks.
"""

import numpy as np
import pytest

from conftest import DENSITY, MASS, RADIUS, make_sim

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
    assert a == pytest.approx(5.0 / 7.0 * G * np.sin(theta), rel=1e-2)
    assert -w * RADIUS == pytest.approx(v, rel=1e-2)  # rolling: v = -w r (w about z)


def test_slides_above_threshold():
    theta = np.radians(55.0)
    assert np.tan(theta) > 3.5 * MU
    a, v, w = measured_acceleration(theta)
    assert a == pytest.approx(G * (np.sin(theta) - MU * np.cos(theta)), rel=1e-2)
    assert -w * RADIUS < 0.9 * v  # slipping


def test_without_rotation_it_slides_like_a_block():
    theta = np.radians(20.0)
    assert MU < np.tan(theta) < 3.5 * MU  # a rolling sphere would roll here
    a, v, w = measured_acceleration(theta, rotation=False)
    assert a == pytest.approx(G * (np.sin(theta) - MU * np.cos(theta)), rel=1e-2)
    assert w == 0.0


def test_without_rotation_it_stays_put_below_the_friction_angle():
    theta = np.radians(10.0)
    assert np.tan(theta) < MU
    a, v, w = measured_acceleration(theta, rotation=False)
    # held by the tangential spring: at most its elastic creep, against 0.3 s x g sin(10 deg)
    assert abs(v) < 1e-3 * G * np.sin(theta) * 0.3
    assert w == 0.0
