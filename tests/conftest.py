"""Fixtures shared by the test folders."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def load_demo(name: str):
    """demos/<name>.py as a module (demos are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "demos" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def settle_demo():
    return load_demo("settle_bed")


@pytest.fixture(scope="session")
def falling_demo():
    return load_demo("falling_particle")


@pytest.fixture(scope="session")
def settled_6mm_bed(settle_demo):
    """The paper's box filled with 6 mm spheres and settled (about a minute, once)."""
    return settle_demo.settle(0.006, verbose=False)


@pytest.fixture(scope="session")
def run_case():
    """run_case(script, ranks, *args): runs a case script serially or under mpiexec
    from the repository root and returns the JSON it prints after 'RESULT '."""
    mpiexec = Path(sys.executable).with_name("mpiexec")

    def run(script: Path, ranks: int, *args: str) -> dict:
        cmd = [sys.executable, str(script), *args]
        if ranks > 1:  # (-m mpi4py: an exception on one rank aborts all, none waits)
            cmd = [str(mpiexec), "-n", str(ranks), sys.executable, "-m", "mpi4py", str(script),
                   *args]
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)
        assert out.returncode == 0, out.stderr[-2000:]
        line = next(l for l in out.stdout.splitlines() if l.startswith("RESULT "))
        return json.loads(line[len("RESULT "):])

    return run
