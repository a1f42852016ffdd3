"""Frozen reference forces: a fixed cluster of overlapping spheres (three radii, two
densities, random velocities and spins) against a plane and a triangle surface, with
friction and k_t = k_n / 2, after 5 steps (so tangential springs hold history).
Forces and torques must match the stored values to 1e-12 relative to the largest
force/torque (measured: identical; the bound allows another compiler's round-off):
any change of the contact law or its bookkeeping shows here. The stored values come
from this code once its analytic tests passed; regenerate them only for an intended
change of the law: `python tests/dem_core/test_reference_forces.py`.

This is a regression, not an oracle. The physics it freezes is tested against
analytic references elsewhere: the normal spring-dashpot for equal and unequal
(radius, density) pairs and walls by test_impacts.py (the restitution and duration
of the effective mass); the tangential spring, its stiffness k_t and its Coulomb cap
by test_incline.py (a block resting at m g sin(theta) / k_t for two k_t, sliding at
g (sin - mu cos)); the torques and spins by test_incline.py (rolling at 5/7 g sin
theta with v = -w r); triangle surfaces against the plane they tessellate by
test_triangle_walls.py; springs carried over steps by test_contact_history.py.
A single pair is also checked against Eq. 6 written out: k delta - C_n v_n, with C_n
from the damping ratio of the requested e (the ratio that test_impacts.py shows to
rebound with e); round-off, measured 0, bound 1e-12."""

import json
from pathlib import Path

import numpy as np

from dem_core import ContactLaw, Simulation, TriangleSurface

DATA = Path(__file__).parent / "data" / "reference_forces.json"


def scene():
    rng = np.random.default_rng(11)
    n = 20
    x = rng.uniform([0.0, 0.0025, 0.0], [0.02, 0.012, 0.02], (n, 3))
    r = rng.choice([0.002, 0.0025, 0.003], n)
    rho = rng.choice([1000.0, 2500.0], n)
    sim = Simulation(ContactLaw(stiffness=1.0e4, restitution=0.6, friction=0.4,
                                tangential_stiffness=5e3), gravity=(0, -9.81, 0), dt=2e-6,
                     overlap_limit=0.0)  # random centres: deep overlaps on purpose
    sim.add_plane((0, 0, 0), (0, 1, 0))
    sim.add_surface(TriangleSurface([[-0.01, -0.01, 0.0], [0.03, -0.01, 0.0], [0.03, 0.03, 0.0],
                                     [-0.01, 0.03, 0.0]], [[0, 1, 2], [0, 2, 3]]))
    sim.add_particles(x, r, rho, rng.normal(0, 0.2, (n, 3)))
    sim.angular_velocities[:] = rng.normal(0, 50.0, (n, 3))
    sim.invalidate()
    sim.step(5)
    return sim


def test_forces_match_frozen_reference():
    sim = scene()
    ref = json.loads(DATA.read_text())
    f_ref, t_ref = np.array(ref["force"]), np.array(ref["torque"])
    assert sim.n_contacts > 10
    assert np.abs(sim.forces - f_ref).max() <= 1e-12 * np.abs(f_ref).max()
    assert np.abs(sim.torques - t_ref).max() <= 1e-12 * np.abs(t_ref).max()


def test_single_pair_matches_eq6_by_hand():
    law = ContactLaw(stiffness=2.0e4, restitution=0.7, friction=0.0)
    sim = Simulation(law, gravity=(0, 0, 0), dt=1e-6)
    r, rho, overlap, vn = 0.003, 1500.0, 1e-5, -0.2
    sim.add_particles([[0, 0, 0], [2 * r - overlap, 0, 0]], r, rho,
                      [[0, 0, 0], [vn, 0, 0]])
    sim.step(0)
    m = rho * 4 / 3 * np.pi * r ** 3
    cn = 2 * law.damping_ratio * np.sqrt(0.5 * m * 2.0e4)
    fn = 2.0e4 * overlap - cn * vn  # vn of 2 relative to 1 along +x is -vn of 1 rel. 2
    assert abs(sim.forces[1, 0] - fn) <= 1e-12 * fn
    assert abs(sim.forces[0, 0] + fn) <= 1e-12 * fn


if __name__ == "__main__":
    s = scene()
    DATA.write_text(json.dumps({"force": s.forces.tolist(), "torque": s.torques.tolist()}))
    print(f"wrote {DATA} ({s.n_contacts} contacts)")
