"""Case scripts run in their own interpreter (serially or under mpiexec), and runs
killed with SIGKILL."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from tests.support.demos import ROOT

#: the case scripts of the tests
CASES = Path(__file__).resolve().parent / "cases"
MPIEXEC = Path(sys.executable).with_name("mpiexec")


def run_case(script: Path, ranks: int, *args: str, timeout: float = 600) -> dict:
    """Runs `script` from the repository root, serially (ranks = 1) or under
    mpiexec -n ranks, and returns the JSON it prints after 'RESULT '."""
    cmd = [sys.executable, str(script), *args]
    if ranks > 1:  # (-m mpi4py: an exception on one rank aborts all, none waits)
        cmd = [str(MPIEXEC), "-n", str(ranks), sys.executable, "-m", "mpi4py", str(script), *args]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-2000:]
    line = next(l for l in out.stdout.splitlines() if l.startswith("RESULT "))  # noqa: E741
    return json.loads(line[len("RESULT "):])


def kill_after(cmd: list, cwd: Path, file: Path, seconds: float) -> int:
    """Starts cmd in its own process group, waits for `file` to appear (a run's first
    checkpoint; at most 120 s), lets it run `seconds` more, then SIGKILLs the whole
    group (mpiexec and its ranks too); returns the process's exit code."""
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 120
    while not file.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    time.sleep(seconds)
    os.killpg(proc.pid, signal.SIGKILL)
    return proc.wait()
