"""Wall loads: the force the particles exert on each wall.

Reference: static equilibrium. Spheres at rest on the floor of a box (not touching
each other or the side walls) press on it with exactly their weight, so the floor's
load is (0, -sum m g, 0), and no other wall carries anything. Under a lid, spheres
pushed up by a body force press on it with that force. After 0.5 s at e = 0.5 the
rebounds have decayed below round-off (measured: both loads equal the weight to the
last bit, the other walls carry exactly 0); bounds 1e-9 relative, 1e-12 of the
weight on the other walls and components.
"""

import numpy as np
import pytest

from dem_core import ContactLaw, Simulation

G = 9.81


def resting_spheres(gravity):
    sim = Simulation(ContactLaw(stiffness=1e4, restitution=0.5, friction=0.3),
                     gravity=(0, gravity, 0))
    sim.add_box((0, 0, 0), (0.1, 0.1, 0.1))
    x = np.array([[a, 0.0052, c] for a in (0.02, 0.05, 0.08) for c in (0.02, 0.05, 0.08)])
    if gravity > 0:
        x[:, 1] = 0.1 - 0.0052
    sim.add_particles(x, 0.005, 1000.0)
    sim.run(0.5)
    return sim


def test_floor_carries_the_weight():
    sim = resting_spheres(-G)
    loads = sim.wall_loads()
    weight = sim.masses.sum() * G
    assert loads.shape == (6, 3)
    assert loads[2] == pytest.approx([0.0, -weight, 0.0], rel=1e-9, abs=1e-12 * weight)
    assert np.abs(np.delete(loads, 2, axis=0)).max() <= 1e-12 * weight


def test_lid_carries_an_upward_push():
    sim = resting_spheres(+G)  # "gravity" up: the spheres rest against the lid
    loads = sim.wall_loads()
    assert loads[3, 1] == pytest.approx(sim.masses.sum() * G, rel=1e-9)
