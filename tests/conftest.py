"""Fixtures shared by the test folders."""

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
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


@pytest.fixture(scope="session")
def kill_after():
    """kill_after(cmd, cwd, file, seconds): start cmd in its own process group, wait for
    `file` to appear (a run's first checkpoint), let it run `seconds` more, then SIGKILL
    the whole group (mpiexec and its ranks too); returns the process's exit code."""

    def kill(cmd: list, cwd: Path, file: Path, seconds: float) -> int:
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + 120
        while not file.exists() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)
        time.sleep(seconds)
        os.killpg(proc.pid, signal.SIGKILL)
        return proc.wait()

    return kill
