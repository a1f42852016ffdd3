"""`gasgrain run` under mpiexec: every run of the study decomposed over the ranks.

Reference: the same scene run serially. The DEM is bit-identical whatever the
decomposition (tests/dem_core/test_parallel_dem.py) and the gas differs only within
its solver's tolerance: GMRES to rtol 1e-10 on block ILU(0), whose blocks differ
between 1 and 2 ranks (block Jacobi), each answer within ~3e-10 of the exact one
(benchmarks/README.md). Carried through the run's 200 coupled steps this gave
differences up to 5e-9 of each sampled figure's largest value (the expansion, a
rise of 5e-4 of the bed's height, the most); the bound is 1e-7, far below any
figure's physical meaning and 10^6 below the samples' own spread in time. A
decomposed run killed with SIGKILL
resumes from its per-rank checkpoints on the same number of ranks and ends with the
uninterrupted run's record (same bound); on another number of ranks the resume is
refused, naming the checkpoint.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.support.demos import SCENE

BIN = Path(sys.executable).parent
GASGRAIN = [sys.executable, "-m", "gasgrain.cli"]
MPI2 = [str(BIN / "mpiexec"), "-n", "2"] + GASGRAIN
RUN = "resolved_6mm_U0.6"
STUDY = ["run", str(SCENE),
         "--set", "vessel.size=[0.04,0.09,0.03]", "--set", "vessel.cells=[4,9,3]",
         "--set", "cases.resolved=[0.006]", "--set", "cases.coarse_grain=[]",
         "--set", "cases.inflow=[0.6]", "--set", "cases.duration=0.4",
         "--set", "cases.sample_after=0.05", "--set", "output.checkpoint_every=0.05"]
SAMPLED = ("gradients", "band_gradients", "wall_load", "expansion")


def run(cmd, tmp, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp, **kw)


def record(folder: Path) -> dict:
    return json.loads((folder / "runs" / f"{RUN}.json").read_text())


def assert_same_samples(a: dict, b: dict) -> None:
    assert a["n_particles"] == b["n_particles"] and a["times"] == b["times"]
    for key in SAMPLED:
        x, y = np.asarray(a[key]), np.asarray(b[key])
        scale = np.abs(x).max()
        assert np.abs(x - y).max() <= 1e-7 * scale, key


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("decomposed")
    cache = ["--cache", str(tmp / "cache")]
    serial = run(GASGRAIN + STUDY + ["--jobs", "1", "-o", "serial"] + cache, tmp)
    assert serial.returncode == 0, serial.stderr[-2000:]
    ranks2 = run(MPI2 + STUDY + ["-o", "ranks2"] + cache, tmp)
    assert ranks2.returncode == 0, ranks2.stderr[-2000:]
    return tmp, cache, ranks2.stdout


def test_decomposed_study_equals_the_serial_one(studies):
    tmp, _, stdout = studies
    assert "each run on 2 MPI ranks" in stdout and stdout.count("wrote ") == 1  # rank 0 only
    whole, split = record(tmp / "serial"), record(tmp / "ranks2")
    assert split["timing"]["ranks"] == 2 and whole["timing"]["ranks"] == 1
    assert len(split["times"]) >= 30
    assert_same_samples(whole, split)
    out = tmp / "ranks2"
    for name in ("summary.json", "table2.csv", "resolved_6mm.csv", "resolved_6mm.png",
                 f"{RUN}/particles_0001.vtp", f"{RUN}/sections.png", f"{RUN}/gas/u.bp"):
        assert (out / name).exists(), name
    points = (out / RUN / "particles_0001.vtp").read_text().split('NumberOfPoints="')[1]
    assert int(points.split('"')[0]) == whole["n_particles"]  # gathered from both ranks
    assert not list((out / RUN).glob("run.ckpt*"))  # a finished run keeps none
    assert (json.loads((out / "summary.json").read_text())["table2"]
            == json.loads((tmp / "serial" / "summary.json").read_text())["table2"])


def test_killed_decomposed_study_resumes_on_as_many_ranks(studies, kill_after):
    tmp, cache, _ = studies
    out = tmp / "killed"
    # into the run, past a checkpoint and some samples
    kill_after(MPI2 + STUDY + ["-o", str(out)] + cache, tmp,
               out / RUN / "run.ckpt.rank1of2.npz", 1.0)
    assert not (out / "runs" / f"{RUN}.json").exists(), "the run finished before the kill"

    serial = run(GASGRAIN + ["run", "--resume", str(out)] + cache, tmp)
    assert serial.returncode == 2 and "Traceback" not in serial.stderr
    assert "another number of MPI ranks" in serial.stderr and "rank0of2" in serial.stderr

    resumed = run(MPI2 + ["run", "--resume", str(out)] + cache, tmp)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert_same_samples(record(tmp / "ranks2"), record(out))


def test_a_checkpoint_one_rank_cannot_read_stops_every_rank(studies, kill_after, tmp_path):
    """Only rank 1's checkpoint is unreadable, so only rank 1 raises: the resume must
    end on every rank (MPI_Abort, exit 2) naming the file, not leave rank 0 waiting."""
    tmp, cache, _ = studies
    out = tmp_path / "bad"
    kill_after(MPI2 + STUDY + ["-o", str(out)] + cache, tmp,
               out / RUN / "run.ckpt.rank1of2.npz", 1.0)
    (out / RUN / "run.ckpt.rank1of2.npz").write_text("not a checkpoint")
    resumed = run(MPI2 + ["run", "--resume", str(out)] + cache, tmp)
    assert resumed.returncode == 2 and "Traceback" not in resumed.stderr
    assert "(rank 1)" in resumed.stderr and "rank1of2.npz cannot be read" in resumed.stderr


MPI4 = [str(BIN / "mpiexec"), "-n", "4"] + GASGRAIN
TWO_INFLOWS = ["--set", "cases.inflow=[0.6,0.8]"]


def test_one_rank_per_run_equals_the_serial_pool(studies, tmp_path):
    """mpiexec -n 2 --ranks-per-run 1: two groups of one rank, each running one of the
    two runs serially, so each run is the serial pool's bit for bit."""
    tmp, cache, _ = studies
    pool = run(GASGRAIN + STUDY + TWO_INFLOWS + ["--jobs", "2", "-o", str(tmp_path / "pool")]
               + cache, tmp)
    assert pool.returncode == 0, pool.stderr[-2000:]
    groups = run(MPI2 + STUDY + TWO_INFLOWS + ["--ranks-per-run", "1", "-o",
                                               str(tmp_path / "groups")] + cache, tmp)
    assert groups.returncode == 0, groups.stderr[-2000:]
    assert "each run on 1 MPI rank(s), 2 side by side" in groups.stdout
    assert "group 1/2" in groups.stdout and "group 2/2" in groups.stdout
    for name in (RUN, "resolved_6mm_U0.8"):
        a, b = (json.loads((tmp_path / f / "runs" / f"{name}.json").read_text())
                for f in ("pool", "groups"))
        assert b["timing"]["ranks"] == 1
        for key in SAMPLED + ("times",):
            assert a[key] == b[key], (name, key)
    summary = json.loads((tmp_path / "groups" / "summary.json").read_text())
    assert summary["ranks_per_run"] == 1 and summary["cases"][0]["inflow"] == [0.6, 0.8]


@pytest.mark.slow  # oversubscribed: 4 ranks on the 2 cores
def test_two_groups_of_two_ranks_run_and_resume(studies, kill_after, tmp_path):
    """mpiexec -n 4 --ranks-per-run 2 (oversubscribed here): killed inside its runs,
    resumed with the same layout; the run at 0.6 m/s, decomposed over its group's two
    ranks, ends with the record of the study decomposed over two ranks (same bound as
    above)."""
    tmp, cache, _ = studies
    out = tmp_path / "groups4"
    cmd = MPI4 + STUDY + TWO_INFLOWS + ["--ranks-per-run", "2", "-o", str(out)] + cache
    kill_after(cmd, tmp, out / RUN / "run.ckpt.rank1of2.npz", 1.0)
    assert not (out / "runs" / f"{RUN}.json").exists(), "the run finished before the kill"
    wrong = run(MPI4 + ["run", "--resume", str(out), "--ranks-per-run", "3"] + cache, tmp)
    assert wrong.returncode == 2 and "--ranks-per-run 3 must be a divisor" in wrong.stderr
    resumed = run(MPI4 + ["run", "--resume", str(out), "--ranks-per-run", "2"] + cache, tmp)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert_same_samples(record(tmp / "ranks2"), record(out))
    assert (out / "runs" / "resolved_6mm_U0.8.json").exists()


def test_groups_share_the_runs_by_their_work():
    """Dearest first, each to the least loaded group: one 2 mm-like run against ten
    small ones fills one group alone; equal runs alternate; every run is given once."""
    from gasgrain.study import share_runs

    assert share_runs([10.0] + [1.0] * 10, 2) == [[0], list(range(1, 11))]
    assert share_runs([1.0, 1.0, 1.0, 1.0], 2) == [[0, 2], [1, 3]]
    shares = share_runs([3.0, 7.0, 2.0, 5.0, 1.0], 3)
    assert sorted(i for s in shares for i in s) == list(range(5)) and shares[0] == [1]
