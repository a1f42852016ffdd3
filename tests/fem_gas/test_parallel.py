"""The same gas problem on 1 and 2 MPI ranks gives the same answer to solver
tolerance (MUMPS LU: round-off, checked at 1e-8 relative)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

CASE = Path(__file__).with_name("bed_case.py")
MPIEXEC = Path(sys.executable).with_name("mpiexec")


def run(ranks, discretisation):
    cmd = [sys.executable, str(CASE), discretisation]
    if ranks > 1:
        cmd = [str(MPIEXEC), "-n", str(ranks)] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600,
                         cwd=Path(__file__).resolve().parents[2])
    assert out.returncode == 0, out.stderr[-2000:]
    line = next(l for l in out.stdout.splitlines() if l.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


@pytest.mark.parametrize("discretisation", ["equal-order", "taylor-hood"])
def test_two_ranks_match_serial(discretisation):
    serial, parallel = run(1, discretisation), run(2, discretisation)
    assert parallel["ranks"] == 2
    for key in ("u_l2", "p_mean", "p_l2"):
        assert parallel[key] == pytest.approx(serial[key], rel=1e-8), key
