"""Rows sorted in space (dem_core.spatial_order): a sort moves rows, never particles.

References: the row-major key of the cells computed in the test, longest extent
slowest; for a sort, the same particles' state before it, by ids, which a
permutation must keep exactly (no arithmetic touches it); for a sorted run, the
unsorted run from the same state, which it may leave only by the order of the pair
sums (round-off, 1e-16 relative per step: over 300 steps of a settling frictional
bed, measured 7e-18 m, bound 1e-12 m). The decomposed runs' counterpart is in
test_parallel_dem.py.
"""

import numpy as np
import pytest

from dem_core import ContactLaw, Simulation
from dem_core.spatial_order import SORT_ABOVE, cell_order, sort_interval

D = 0.004


def test_cell_order_is_row_major_longest_extent_slowest():
    rng = np.random.default_rng(1)
    x = rng.uniform(0.0, 1.0, (500, 3)) * [0.1, 0.3, 0.05]  # longest y, then x, then z
    order = cell_order(x, 0.01)
    q = np.floor((x[order] - x.min(axis=0)) / 0.01).astype(int)
    keys = [(iy, ix, iz) for ix, iy, iz in q]
    assert sorted(order.tolist()) == list(range(500))
    assert keys == sorted(keys)


def settling_bed(seed: int = 2) -> Simulation:
    """300 frictional spheres dropped in a box in random row order, part-settled (pairs
    and walls in contact, with springs)."""
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(*(np.arange(n) for n in (10, 3, 10)), indexing="ij"), -1)
    x = D * (0.6 + 1.05 * g.reshape(-1, 3)) + rng.uniform(-2e-4, 2e-4, (300, 3))
    sim = Simulation(ContactLaw(1e4, 0.5, 0.3))
    sim.add_box((0, 0, 0), (0.045, 0.05, 0.045))
    sim.add_particles(x[rng.permutation(300)], D / 2, 1000.0,
                      rng.uniform(-0.2, 0.2, (300, 3)))
    sim.step(15_000)
    return sim


def by_id(sim: Simulation) -> dict:
    rows = np.argsort(sim.ids)
    h = sim.contact_history()
    pairs = {tuple(sorted(map(int, ids))): tuple(np.round(s * (1 if ids[0] < ids[1] else -1), 15))
             for ids, s in zip(h.pair_ids, h.pair_springs)}
    walls = {(int(i), int(k)): tuple(s) for i, k, s in zip(h.wall_ids, h.wall_keys, h.wall_springs)}
    return dict(arrays=[np.array(a)[rows] for a in (sim.positions, sim.velocities,
                                                    sim.angular_velocities, sim.forces,
                                                    sim.torques, sim.radii, sim.masses)],
                pairs=pairs, walls=walls)


def test_a_sort_moves_rows_with_their_state_and_springs():
    sim = settling_bed()
    before = by_id(sim)
    assert len(before["pairs"]) > 100 and len(before["walls"]) > 50
    order = sim.sort_spatially()
    after = by_id(sim)
    assert not np.array_equal(order, np.arange(300))
    for a, b in zip(before["arrays"], after["arrays"]):
        assert np.array_equal(a, b)
    assert after["pairs"] == before["pairs"] and after["walls"] == before["walls"]
    np.testing.assert_array_equal(sim.rows_of(sim.ids[[5, 7]]), [5, 7])


def test_a_sorted_run_is_the_unsorted_run():
    a, b = settling_bed(), settling_bed()
    b.sort_every = 40
    a.step(300)
    b.step(300)
    assert b.steps == a.steps == 15_300
    pa, pb = by_id(a)["arrays"][0], by_id(b)["arrays"][0]
    assert np.abs(pa - pb).max() <= 1e-12
    assert np.abs(pa - by_id(settling_bed())["arrays"][0]).max() > 1e-5  # it moved


def test_gas_state_follows_its_particles():
    sim = settling_bed()
    sim.enable_gas("di_felice", density=1.2, viscosity=1.8e-5)
    sim.gas_velocity[:] = sim.positions * 10.0  # a value that names its particle
    sim.gas_fraction[:] = sim.ids / 1000.0
    sim.sort_spatially()
    np.testing.assert_array_equal(sim.gas_velocity, sim.positions * 10.0)
    np.testing.assert_array_equal(sim.gas_fraction, sim.ids / 1000.0)


def test_sort_interval_and_bad_settings():
    assert sort_interval(SORT_ABOVE - 1) == 0 and sort_interval(SORT_ABOVE) > 0
    sim = settling_bed()
    for bad in (-1, 2.5):
        with pytest.raises(ValueError, match="sort_every must be a whole number"):
            sim.sort_every = bad
    with pytest.raises(ValueError, match="no particle with id 999"):
        sim.rows_of([999])
