"""Coupled runs on several ranks (the DEM decomposed by the gas mesh's partition):
a packed bed of 2,890 spheres with gas at a quarter of lift-off, 10 coupled steps,
serial against mpiexec -n 2 and -n 3.

The DEM differs from the serial run only by the summation order of pair forces
(round-off); the gas is solved with MUMPS LU, whose parallel answer differs from the
serial one by round-off too (tests/fem_gas/test_parallel.py). So the bed's
pressure drop, the total drag and the particles' mean height must agree with the
serial run to round-off: measured 3e-14 relative, bound 1e-8 (the LU's round-off
grows with the matrix's condition); no particle may be lost.
"""

import pytest

from tests.support.processes import CASES

CASE = CASES / "parallel_bed_case.py"


@pytest.fixture(scope="module")
def serial(run_case):
    return run_case(CASE, 1)


@pytest.mark.parametrize("ranks", [2, 3])
def test_packed_bed_pressure_drop_matches_serial(run_case, serial, ranks):
    parallel = run_case(CASE, ranks)
    assert parallel["ranks"] == ranks
    assert parallel["count"] == serial["count"] == 2890
    assert serial["dp"] > 5.0  # the bed carries a real pressure drop (Pa)
    for key in ("dp", "drag_y", "y_mean"):
        assert parallel[key] == pytest.approx(serial[key], rel=1e-8), key
