"""Contact history travels with the particles, keyed by ids.

Reference: the uninterrupted run itself. A frictional bed (plane side walls, a
triangulated floor) is re-created in reversed row order with the same ids, and its
springs are handed over with set_contact_history (and the last step's forces with
restore_forces): it must then follow the original trajectory to round-off: rows in
another order sum forces in another order, nothing else (measured 5e-17 m over 300
steps; bound 1e-12 m). Without the hand-over the same copy departs by 1.5e-6 m
(measured; checked > 1e-9 m), so the check can fail. The same for two materials under
Hertz-Mindlin with EPSD rolling resistance (six history values per contact: the
tangential and the rolling spring; the materials come back by row).
"""

import numpy as np
import pytest

from dem_core import ContactModel, Material, Simulation
from tests.support.dem import DENSITY, RADIUS, grid_surface, make_sim

BOX = 0.03
HERTZ = ContactModel([Material("glass", 2500.0, youngs_modulus=5e6, restitution=0.6,
                               friction=0.3, rolling_friction=0.05),
                      Material("polymer", 1000.0, youngs_modulus=2e6, restitution=0.8,
                               friction=0.4, rolling_friction=0.1)],
                     law="hertz_mindlin", rolling="epsd")


def build(x, v, w, ids, r, law, materials=None):
    if law == "hertz":
        sim = Simulation(HERTZ, gravity=(0, -9.81, 0), dt=1e-5)
    else:
        sim = make_sim(restitution=0.5, friction=0.3, gravity=(0, -9.81, 0), dt=2e-5)
    for axis in (0, 2):
        e = np.eye(3)[axis]
        sim.add_plane(-0.5 * BOX * e, e)
        sim.add_plane(0.5 * BOX * e, -e)
    sim.add_surface(grid_surface(6, size=0.08))  # floor y = 0
    if law == "hertz":
        sim.add_particles(x, r, velocities=v, ids=ids,
                          material=materials if materials is not None else [0, 1] * (len(x) // 2))
    else:
        sim.add_particles(x, r, DENSITY, v, ids=ids)
    sim.angular_velocities[:] = w
    sim.invalidate()
    return sim


@pytest.fixture(scope="module", params=["linear", "hertz"])
def settled(request):
    g = (np.arange(4) - 1.5) * 2.2 * RADIUS
    x = np.array([(a, RADIUS * (1.2 + 2.3 * k), c) for k in range(6) for a in g for c in g])
    x[:, [0, 2]] += np.random.default_rng(7).uniform(-2e-4, 2e-4, (len(x), 2))
    sim = build(x, np.zeros_like(x), np.zeros_like(x), None, RADIUS, request.param)
    sim.law = request.param
    sim.run(0.15)
    return sim


def by_id(sim, a):
    return a[np.argsort(sim.ids)]


def copy_reversed(src, with_history):
    rows = np.arange(src.n_particles)[::-1]
    sim = build(src.positions[rows], src.velocities[rows], src.angular_velocities[rows],
                src.ids[rows], src.radii[rows], src.law, src.materials[rows])
    if with_history:
        sim.set_contact_history(src.contact_history())
    sim.restore_forces(src.forces[rows], src.torques[rows])
    return sim


def test_history_moves_with_particles(settled):
    hist = settled.contact_history()
    assert len(hist.pair_ids) > 50 and len(hist.wall_ids) > 10  # springs exist to move
    copy = copy_reversed(settled, with_history=True)
    plain = copy_reversed(settled, with_history=False)
    for s in (settled, copy, plain):
        s.step(300)
    x_ref = by_id(settled, settled.positions)
    assert np.abs(by_id(copy, copy.positions) - x_ref).max() < 1e-12
    assert np.abs(by_id(plain, plain.positions) - x_ref).max() > 1e-9


def test_history_round_trip_and_subset(settled):
    hist = settled.contact_history()
    some = settled.ids[:5]
    part = hist.for_particles(some)
    assert np.isin(part.pair_ids, some).any(axis=1).all()
    assert len(part.pair_ids) < len(hist.pair_ids)
    copy = copy_reversed(settled, with_history=True)
    again = copy.contact_history()
    key = lambda h: {tuple(sorted(p)): (s if p[0] < p[1] else -s).round(18).tobytes()  # noqa: E731
                     for p, s in zip(h.pair_ids, h.pair_springs)}
    assert key(again) == key(hist)


def test_history_naming_unknown_ids_is_refused(settled):
    hist = settled.contact_history()
    sim = build(settled.positions[:3], np.zeros((3, 3)), np.zeros((3, 3)),
                settled.ids[:3], RADIUS, settled.law, settled.materials[:3])
    with pytest.raises(ValueError, match="not in the system"):
        sim.set_contact_history(hist)


def test_checkpoint_restores_the_run_bit_for_bit(settled):
    """dem_core.state: a capture, restored into a simulation of the same walls and law,
    continues exactly as the run it was taken from (positions and spins equal bit for
    bit after 300 more steps), for either law: materials and the law's history width
    are in the captured state."""
    from dem_core import state

    source = copy_reversed(settled, with_history=True)
    captured = state.capture(source)
    restored = build(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), [], RADIUS,
                     settled.law, [])
    state.restore(restored, captured)
    for s in (source, restored):
        s.step(300)
    assert np.array_equal(restored.positions, source.positions)
    assert np.array_equal(restored.angular_velocities, source.angular_velocities)
    assert np.array_equal(restored.materials, source.materials)
