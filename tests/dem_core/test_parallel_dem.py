"""The parallel DEM (dem_core.parallel over coupling.partition), serial against
mpiexec -n 2 and -n 3 (oversubscribed on two cores), on the box mesh cut in slabs.

Collisions across rank boundaries: ghosts are exact copies and an owned-ghost pair is
evaluated from the same numbers on both ranks, so the only possible difference from
the serial run is the order in which a particle's pair forces are summed (round-off,
1e-16 relative per step); over 4,000 steps of frictional collisions, wall impacts,
rolling and stacks sliding across the boundaries (their pair and floor springs migrate
with them: dropping the migrants' springs moves them by 2e-5 m), the bound is
1e-12 m (measured: 2e-16 m), and 1e-9 rad/s for spins of ~100 rad/s (measured 7e-12).
Settling: a collapsing bed is chaotic, so runs differ once round-off differs; its
solid fraction (0.542 serial) is a statistic of one realisation, compared with the
serial one to 0.01 (measured: 2.4e-3 on 2 ranks, 4e-5 on 3), and the particle count
must be exact.
"""

import numpy as np
import pytest

from tests.support.processes import CASES

CASE = CASES / "parallel_dem_case.py"


@pytest.fixture(scope="module", params=["linear", "hertz"])
def serial_collision(run_case, tmp_path_factory, request):
    out = tmp_path_factory.mktemp("collision") / "serial.npy"
    run_case(CASE, 1, "collision", str(out), request.param)
    return request.param, np.load(out)


@pytest.mark.parametrize("ranks", [2, 3])
def test_collisions_across_ranks_match_serial(run_case, serial_collision, tmp_path, ranks):
    """The linear law, and two materials under Hertz-Mindlin with EPSD rolling on walls
    of a third: decomposed runs follow the serial one to round-off."""
    law, serial_collision = serial_collision
    out = tmp_path / f"ranks{ranks}.npy"
    result = run_case(CASE, ranks, "collision", str(out), law)
    frames = np.load(out)
    assert result["migrated"] >= ranks, "the runners must cross rank boundaries"
    assert frames.shape == serial_collision.shape
    moved = np.abs(serial_collision[-1, :, :3] - serial_collision[0, :, :3]).max()
    assert moved > 0.02  # the particles did travel and collide
    assert np.abs(frames[..., :3] - serial_collision[..., :3]).max() <= 1e-12
    assert np.abs(frames[..., 3:] - serial_collision[..., 3:]).max() <= 1e-9


@pytest.mark.parametrize("ranks", [1, 2])
def test_rows_sorted_in_space_follow_the_unsorted_run(run_case, serial_collision, tmp_path,
                                                       ranks):
    """Rows sorted every 7 steps (dem_core.spatial_order), serially and on 2 ranks:
    only the order of the pair sums changes, so the bounds above hold."""
    law, serial_collision = serial_collision
    out = tmp_path / f"sorted{ranks}.npy"
    run_case(CASE, ranks, "collision", str(out), law, "sorted")
    frames = np.load(out)
    assert np.abs(frames[..., :3] - serial_collision[..., :3]).max() <= 1e-12
    assert np.abs(frames[..., 3:] - serial_collision[..., 3:]).max() <= 1e-9


def test_settling_conserves_particles_and_packing(run_case):
    serial = run_case(CASE, 1, "settle")
    for ranks in (2, 3):
        parallel = run_case(CASE, ranks, "settle")
        assert parallel["count"] == serial["count"] == 2700
        assert parallel["steps"] == 10_000
        assert parallel["migrated"] > 0
        assert abs(parallel["fraction"] - serial["fraction"]) <= 0.01, (parallel, serial)


@pytest.mark.parametrize("ranks", [2, 3])
def test_lost_particles_and_small_cells_stop_every_rank(run_case, ranks):
    """Both failures are raised on every rank (no rank left waiting) with a message
    naming the step, counts and masses per rank, or the slab thinner than the contact
    reach; a sphere larger than the cells runs where no slab lies between two others."""
    errors = run_case(CASE, ranks, "lost")
    assert errors["lost"].startswith("ParticlesLostError: step ")
    assert "hold 3 particles" in errors["lost"] and "but 4" in errors["lost"]
    assert all(f"rank {r}: holds" in errors["lost"] for r in range(ranks))
    if ranks == 2:
        assert errors["cutoff"] is None
    else:
        assert "rank 1's part of the gas mesh is thinner than the contact reach" in \
            errors["cutoff"] and "between ranks 0 and 2" in errors["cutoff"]


@pytest.mark.parametrize("ranks", [1, 2, 3])
def test_springs_given_before_the_first_step_are_held(run_case, ranks):
    """Springs given by set_contact_history are the simulation's from then on: before
    any step (which hands them to the ranks) contact_history() holds each once, on the
    rank of its pair's first particle, so a bed captured then keeps them all (15 pair
    and 16 floor springs across the slab boundaries; their sum exactly)."""
    held = run_case(CASE, ranks, "springs")
    assert (held["pairs"], held["walls"]) == (15, 16)
    assert held["spring_sum"] == pytest.approx(15 * 3 * 1e-6 + 16 * 3 * 2e-6, rel=1e-12)
