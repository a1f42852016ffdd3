"""The same gas problem on 1 and 2 MPI ranks gives the same answer to solver
tolerance (MUMPS LU: round-off, measured 7e-15 relative; checked at 1e-8, as the
LU's round-off grows with the matrix's condition)."""

import pytest

from tests.support.processes import CASES

CASE = CASES / "gas_bed_case.py"


@pytest.mark.parametrize("discretisation", ["equal-order", "taylor-hood"])
def test_two_ranks_match_serial(run_case, discretisation):
    serial, parallel = run_case(CASE, 1, discretisation), run_case(CASE, 2, discretisation)
    assert parallel["ranks"] == 2
    for key in ("u_l2", "p_mean", "p_l2"):
        assert parallel[key] == pytest.approx(serial[key], rel=1e-8), key
