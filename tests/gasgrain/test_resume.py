"""A study killed with SIGKILL mid-way resumes from its checkpoints
(`gasgrain run --resume DIR`) and finishes with the result of an uninterrupted run.

Reference: the uninterrupted run of the same scene (a small box of 6 mm spheres, two
inflow velocities, run one after the other). The killed study's process group gets
SIGKILL while its first run is between checkpoints; what it had sampled is on disk
(the series file, flushed per sample). After --resume every run's record (times,
pressure gradients, expansion, wall loads, counts) equals the uninterrupted one
exactly: the restart is bit for bit, and the samples taken after the last checkpoint
are taken again, not duplicated.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GASGRAIN = [sys.executable, "-m", "gasgrain.cli"]
SCENE = ["run", str(ROOT / "demos" / "scenes" / "fluidised_bed.toml"),
         "--set", "vessel.size=[0.03,0.09,0.03]", "--set", "vessel.cells=[3,9,3]",
         "--set", "cases.resolved=[0.006]", "--set", "cases.coarse_grain=[]",
         "--set", "cases.inflow=[0.6,2.0]", "--set", "cases.duration=0.5",
         "--set", "cases.sample_after=0.05", "--set", "output.checkpoint_every=0.05",
         "--set", "output.snapshot=false", "--jobs", "1"]
PHYSICS = ("times", "gradients", "band_gradients", "expansion", "wall_load", "left",
           "kinetic_energy", "n_particles")


def records(folder: Path) -> dict:
    return {p.name: {k: json.loads(p.read_text())[k] for k in PHYSICS}
            for p in sorted((folder / "runs").glob("*_U*.json"))}


def test_killed_study_resumes_to_the_same_result(tmp_path):
    cache = ["--cache", str(tmp_path / "cache")]
    done = subprocess.run(GASGRAIN + SCENE + ["-o", str(tmp_path / "whole")] + cache,
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]

    out = tmp_path / "killed"
    proc = subprocess.Popen(GASGRAIN + SCENE + ["-o", str(out)] + cache, cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    first = out / "runs" / "resolved_6mm_U0.6.ckpt.npz"
    deadline = time.monotonic() + 120
    while not first.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    time.sleep(0.3)  # into the run, past a checkpoint and some samples
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert not (out / "summary.json").exists(), "the study finished before it was killed"
    kept = (out / "runs" / "resolved_6mm_U0.6.series.csv").read_text().splitlines()
    assert len(kept) > 1  # header and the samples up to the kill

    resumed = subprocess.run(GASGRAIN + ["run", "--resume", str(out)] + cache,
                             capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert "resuming" in resumed.stdout
    assert records(out) == records(tmp_path / "whole")
    assert len(records(out)) == 2
    series = (out / "runs" / "resolved_6mm_U0.6.series.csv").read_text().splitlines()
    assert len(series) == 1 + len(records(out)["resolved_6mm_U0.6.json"]["times"])


def test_resume_refuses_a_folder_without_a_study(tmp_path):
    out = subprocess.run(GASGRAIN + ["run", "--resume", str(tmp_path)], capture_output=True,
                         text=True, timeout=120, cwd=tmp_path)
    assert out.returncode == 2
    assert "no study to resume" in out.stderr
