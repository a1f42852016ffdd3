"""A study killed with SIGKILL mid-way resumes from its checkpoints
(`gasgrain run --resume DIR`) and finishes with the result of an uninterrupted run.

Reference: the uninterrupted run of the same scene (a small box of 6 mm spheres, two
inflow velocities, run one after the other). The killed study's process group gets
SIGKILL while its first run is between checkpoints; what it had sampled is on disk
(the run's probes.csv, flushed per sample). After --resume every run's record (times,
pressure gradients, expansion, wall loads, counts) equals the uninterrupted one
exactly: the restart is bit for bit, and the samples taken after the last checkpoint
are taken again, not duplicated.
"""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from tests.support.demos import SCENE

GASGRAIN = [sys.executable, "-m", "gasgrain.cli"]
STUDY = ["run", str(SCENE),
         "--set", "vessel.size=[0.03,0.09,0.03]", "--set", "vessel.cells=[3,9,3]",
         "--set", "cases.resolved=[0.006]", "--set", "cases.coarse_grain=[]",
         "--set", "cases.inflow=[0.6,2.0]", "--set", "cases.duration=0.5",
         "--set", "cases.sample_after=0.05", "--set", "output.checkpoint_every=0.05",
         "--set", "output.snapshot=false", "--jobs", "1"]
PHYSICS = ("times", "gradients", "band_gradients", "expansion", "wall_load", "left",
           "kinetic_energy", "rise_velocity", "n_particles")


def records(folder: Path) -> dict:
    return {p.name: {k: json.loads(p.read_text())[k] for k in PHYSICS}
            for p in sorted((folder / "runs").glob("*_U*.json"))}


def test_killed_study_resumes_to_the_same_result(tmp_path, kill_after):
    cache = ["--cache", str(tmp_path / "cache")]
    done = subprocess.run(GASGRAIN + STUDY + ["-o", str(tmp_path / "whole")] + cache,
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]

    out = tmp_path / "killed"
    # into the run, past a checkpoint and some samples
    code = kill_after(GASGRAIN + STUDY + ["-o", str(out)] + cache, tmp_path,
                      out / "resolved_6mm_U0.6" / "run.ckpt.npz", 0.3)
    assert code == -signal.SIGKILL
    assert not (out / "summary.json").exists(), "the study finished before it was killed"
    kept = (out / "resolved_6mm_U0.6" / "probes.csv").read_text().splitlines()
    assert len(kept) > 1  # header and the samples up to the kill

    resumed = subprocess.run(GASGRAIN + ["run", "--resume", str(out)] + cache,
                             capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert "resuming" in resumed.stdout
    assert records(out) == records(tmp_path / "whole")
    assert len(records(out)) == 2
    with (out / "resolved_6mm_U0.6" / "probes.csv").open() as fh:
        times = [float(row["time"]) for row in csv.DictReader(fh)]
    assert times == sorted(set(times))  # every sample once, in order: none taken twice
    assert all(min(abs(t - u) for u in times) < 1e-8
               for t in records(out)["resolved_6mm_U0.6.json"]["times"])


def test_resume_refuses_a_folder_without_a_study(tmp_path):
    out = subprocess.run(GASGRAIN + ["run", "--resume", str(tmp_path)], capture_output=True,
                         text=True, timeout=120, cwd=tmp_path)
    assert out.returncode == 2
    assert "no study to resume" in out.stderr


def test_resume_validates_the_folders_scene(tmp_path):
    """A scene.json is validated again (so keys the schema gained since it was
    written get their defaults): a value this version refuses is named, without a
    traceback, before any work."""
    from gasgrain.scene import load

    scene = load(SCENE)
    scene.gas.drag = "stokes"
    (tmp_path / "scene.json").write_text(json.dumps(scene.as_dict()))
    out = subprocess.run(GASGRAIN + ["run", "--resume", str(tmp_path)], capture_output=True,
                         text=True, timeout=120, cwd=tmp_path)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "not a scene this version can run" in out.stderr and "gas.drag" in out.stderr


def stat_fields(pid: int) -> list[str] | None:
    """State, parent, ... of a process (from /proc); None when it is gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def alive(pid: int) -> bool:
    fields = stat_fields(pid)
    return fields is not None and fields[0] != "Z"  # a zombie has exited


def children(pid: int) -> list[int]:
    return [int(p.name) for p in Path("/proc").iterdir()
            if p.name.isdigit() and (stat_fields(int(p.name)) or [None, None])[1] == str(pid)]


def test_killed_study_leaves_no_worker_running(tmp_path):
    """SIGKILL to the study's own process only (as `kill -9 PID` does; a scheduler
    or Ctrl-C reaches the whole group): its pool workers notice their parent is gone
    and exit within about a second, instead of running on orphaned."""
    out = tmp_path / "killed"
    proc = subprocess.Popen(GASGRAIN + STUDY + ["-o", str(out), "--cache", str(tmp_path)],
                            cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    first = out / "resolved_6mm_U0.6" / "run.ckpt.npz"
    deadline = time.monotonic() + 120
    while not first.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    workers = children(proc.pid)
    assert first.exists() and workers
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if alive(w)]
