"""A run that stops on an instability ends `gasgrain run` with the monitor's message
and exit status 2, not a traceback.

The tiny box (3 x 9 x 3 cells, 6 mm spheres) is settled with an overlap limit of
0.2 % of a diameter: settling beds overlap by ~1-3 %, so the monitor must stop it
within the first contacts (measured: step 6,228 of the fill, 2 s in all)."""

import subprocess
import sys

from tests.support.demos import ROOT, SCENE


def test_an_unstable_run_stops_with_its_reason_and_no_traceback(tmp_path):
    cmd = [sys.executable, "-m", "gasgrain.cli", "run",
           str(SCENE),
           "--set", "vessel.size=[0.03,0.09,0.03]", "--set", "vessel.cells=[3,9,3]",
           "--set", "cases.resolved=[0.006]", "--set", "cases.coarse_grain=[]",
           "--set", "cases.inflow=[0.6]", "--set", "cases.duration=0.1",
           "--set", "cases.sample_after=0.05", "--set", "output.snapshot=false",
           "--set", "contact.overlap_limit=0.002", "--jobs", "1",
           "-o", str(tmp_path / "out"), "--cache", str(tmp_path / "cache")]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 2, out.stderr[-2000:]
    assert "a run stopped" in out.stderr and "overlaps" in out.stderr
    assert "Traceback" not in out.stderr
