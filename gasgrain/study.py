"""Runs a fluidised-bed scene: settle once per size, then every (case, inflow) run,
then tables, figures and summary.json. Serial: the runs go side by side to a pool of
worker processes (independent serial runs: on a few cores the cheapest way to use
them all). Under mpiexec: each run is decomposed over the ranks, one after another
(for beds too large for one core's memory or patience); with ranks_per_run = k the
world's N ranks form N/k groups (MPI_Comm_split), each running its share of the runs
decomposed over its k ranks, side by side (a study on a cluster allocation).

Each run is a bed run (gasgrain.fluidised_bed.run) in the folder <run>/: its samples
in probes.csv (flushed as taken), a checkpoint run.ckpt.npz (one per rank for a
decomposed run) every output.checkpoint_every; a finished run is written to
runs/<run>.json at once. resume_study() carries on a stopped or killed study in its
folder: finished runs are read back, checkpointed ones continue (a serial one bit for
bit; a decomposed one on the same number of ranks), the others start.
"""

from __future__ import annotations

import csv
import json
import multiprocessing as mp
import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from mpi4py import MPI

from gasgrain.analysis import analyse_case
from gasgrain.cases import cases_of, run_duration, run_name
from gasgrain.fluidised_bed import (RunResult, dem_dt, new_simulation, result_from_json,
                                    result_json, run_inflow, settled_bed)
from gasgrain.figures import gradient_figure
from gasgrain.paper import TABLE2, TABLE3
from gasgrain.progress import Progress
from gasgrain.materials import as_written
from gasgrain.scene import SceneError, validate
from gasgrain.scene_model import StudyScene


_progress = None  # in a pool worker: the queue to the study's progress bar


def _init_worker(study_pid: int, progress) -> None:
    """Pool initializer: keep the progress queue, and exit within a second once the
    study's process is gone (killed rather than interrupted) instead of running on,
    orphaned, on a core nobody watches."""
    global _progress
    _progress = progress

    def watch():
        while os.getppid() == study_pid:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _settle_task(scene, case, cache):
    return settled_bed(scene, case, cache)["packing"]


def _run_task(scene, case, inflow, cache, out):
    bed = settled_bed(scene, case, cache)
    return run_inflow(scene, case, bed, inflow, out,
                      report=lambda dt, steps: _progress.put((dt, steps)))


class NotAStudyFolder(ValueError):
    """--resume named a folder that holds no study."""


def resume_study(out: Path, cache: Path, jobs: int | None = None,
                 ranks_per_run: int | None = None) -> dict:
    """Carry on the study in `out` (its scene.json) where it stopped. The scene is
    validated again, so keys added to the schema since it was written get their
    defaults. Under mpiexec rank 0 reads it and sends it to the others: run_study
    rewrites the file on rank 0, and a rank reading it meanwhile would find it cut
    short, stop alone and leave the others waiting for ever."""
    comm = MPI.COMM_WORLD
    scene, problem = None, None
    if comm.rank == 0:
        try:
            scene = _saved_scene(out)
        except NotAStudyFolder as e:
            problem = str(e)
    scene, problem = comm.bcast((scene, problem))
    if problem is not None:
        raise NotAStudyFolder(problem)
    return run_study(scene, out, cache, jobs, ranks_per_run)


def _saved_scene(out: Path) -> dict:
    try:
        scene = json.loads((out / "scene.json").read_text())
    except (OSError, ValueError):
        raise NotAStudyFolder(f"{out} holds no study to resume (no readable scene.json); "
                              f"give the folder a `gasgrain run` wrote") from None
    try:
        return validate(scene)
    except SceneError as e:
        raise NotAStudyFolder(f"{out}/scene.json is not a scene this version can run: "
                              f"{e}") from None


def run_study(scene: StudyScene, out: Path, cache: Path, jobs: int | None = None,
              ranks_per_run: int | None = None) -> dict:
    """Every (case, inflow) run of the scene, then its tables, figures and summary.
    Serial: the runs go to a pool of `jobs` processes (default: the cores). Under
    mpiexec: each run is decomposed over `ranks_per_run` ranks (default: all), the
    groups side by side, each group's runs one after another (rank 0 of a run writes
    its files, rank 0 of the world the study's; every rank returns the summary)."""
    comm = MPI.COMM_WORLD
    root = comm.rank == 0
    k = ranks_per_run or comm.size
    if comm.size % k:
        raise ValueError(f"ranks_per_run = {k} does not divide the {comm.size} MPI ranks")
    jobs = 1 if comm.size > 1 else jobs or os.cpu_count() or 1
    if root:
        (out / "runs").mkdir(parents=True, exist_ok=True)
        (out / "scene.json").write_text(json.dumps(as_written(scene), indent=1))
    comm.Barrier()
    cases = cases_of(scene)
    t_start = time.perf_counter()
    # settle each distinct bed once (coarse grains share their coarse particles' bed)
    beds = {}
    for case in cases:
        beds.setdefault(_bed_key(scene, case), case)
    results: dict[str, list[RunResult]] = {c.name: [] for c in cases}
    todo = []
    for c in cases:
        for u in scene.cases.inflow:
            done = out / "runs" / f"{run_name(c, u)}.json"
            if done.exists():  # a resumed study: this run finished before
                results[c.name].append(result_from_json(json.loads(done.read_text())))
            else:
                todo.append((c, u))

    def finished(case, u, r: RunResult, writer: bool = root) -> None:
        results[case.name].append(r)
        if writer:
            (out / "runs" / f"{run_name(case, u)}.json").write_text(json.dumps(result_json(r)))

    if root:
        print(f"settling {len(beds)} bed(s) ...", flush=True)
    if k < comm.size:
        packing = _run_in_groups(scene, beds, todo, cache, out, k, finished)
        for c, u in todo:  # every group's runs, from the files their groups wrote
            if root and not any(r.inflow == u for r in results[c.name]):
                done = out / "runs" / f"{run_name(c, u)}.json"
                results[c.name].append(result_from_json(json.loads(done.read_text())))
    else:
        run_all = _run_decomposed if comm.size > 1 else _run_in_pool
        packing = run_all(scene, beds, todo, cache, out, jobs, finished)
    summary = None
    if root:
        summary = {"cases": [], "wall_s": time.perf_counter() - t_start, "jobs": jobs,
                   "ranks": comm.size, "ranks_per_run": k}
        for case in cases:
            row = analyse_case(case, packing[_bed_key(scene, case)], results[case.name], scene)
            summary["cases"].append(row)
            write_case_csv(out / f"{case.name}.csv", results[case.name])
            gradient_figure(out / f"{case.name}.png", row, scene.gas.density,
                            scene.gas.viscosity)
        summary["table2"] = table2(summary["cases"])
        summary["table3"] = table3(summary["cases"])
        write_csv(out / "table2.csv", summary["table2"])
        write_csv(out / "table3.csv", summary["table3"])
        (out / "summary.json").write_text(json.dumps(summary, indent=1))
    return comm.bcast(summary)


def _bed_key(scene: StudyScene, case) -> tuple:
    """Cases with the same key share one settled bed."""
    return case.diameter, case.coarse and scene.contact.scale_contacts


def _simulated(scene: StudyScene, todo: list) -> float:
    """Simulated seconds of the runs `todo` (the progress bar's total)."""
    return sum(run_duration(scene, u) for _, u in todo)


def _run_in_pool(scene, beds, todo, cache, out, jobs, finished) -> dict:
    """Settle the beds, then run `todo` side by side in `jobs` processes; returns the
    beds' packing figures."""
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker,
                             initargs=(os.getpid(), queue)) as pool:
        futures = {pool.submit(_settle_task, scene, c, cache): k for k, c in beds.items()}
        packing = {futures[f]: f.result() for f in as_completed(futures)}
        bar = Progress(_simulated(scene, todo), f"{len(todo)} coupled runs")
        drain = threading.Thread(target=bar.follow, args=(queue,), daemon=True)
        drain.start()
        futures = {pool.submit(_run_task, scene, c, u, cache, out): (c, u) for c, u in todo}
        try:
            for f in as_completed(futures):
                finished(*futures[f], f.result())
        except BaseException:
            for f in futures:  # a failed run ends the study: start no more
                f.cancel()
            raise
        finally:  # the bar's thread ends with the study
            queue.put(None)
            drain.join()
            bar.close()
    return packing


def _settle_on_root(scene, beds, cache) -> dict:
    """Settle the beds on rank 0 of the world (serial DEM runs); returns their packing
    figures on every rank."""
    comm = MPI.COMM_WORLD
    if comm.rank == 0:
        for case in beds.values():
            settled_bed(scene, case, cache)
    comm.Barrier()  # the beds are in the cache for every rank to read
    return {k: settled_bed(scene, c, cache)["packing"] for k, c in beds.items()}


def _dem_work_per_second(scene: StudyScene, case, bed: dict) -> float:
    """Particles x DEM steps per simulated second of the case: what sets a run's cost
    on beds of different sizes."""
    sim = new_simulation(scene, case)
    sim.add_particles(bed["x"][:1], bed["r"][:1], material=bed["materials"][:1])
    return len(bed["r"]) / dem_dt(scene, sim)


def share_runs(work: list[float], groups: int) -> list[list[int]]:
    """Runs (by index) for each group: the dearest first, each to the group with the
    least work so far (ties to the lowest group), so that the groups end together."""
    shares, totals = [[] for _ in range(groups)], [0.0] * groups
    for i in sorted(range(len(work)), key=lambda i: -work[i]):
        g = totals.index(min(totals))
        shares[g].append(i)
        totals[g] += work[i]
    return shares


def _run_in_groups(scene, beds, todo, cache, out, ranks_per_run, finished) -> dict:
    """Settle the beds, then split the world into groups of `ranks_per_run` ranks that
    share the runs by their DEM work (share_runs); each runs its share decomposed over
    its ranks (serial for one rank), dearest first, and reports each finished run on a
    line. Returns the beds' packing figures once every group is done."""
    world = MPI.COMM_WORLD
    packing = _settle_on_root(scene, beds, cache)
    g, groups = world.rank // ranks_per_run, world.size // ranks_per_run
    group = world.Split(color=g, key=world.rank)
    rate = {c.name: _dem_work_per_second(scene, c, settled_bed(scene, c, cache))
            for c in {c.name: c for c, _ in todo}.values()}
    work = [rate[c.name] * run_duration(scene, u) for c, u in todo]
    mine = [todo[i] for i in share_runs(work, groups)[g]]
    for i, (case, u) in enumerate(mine):
        r = run_inflow(scene, case, settled_bed(scene, case, cache), u, out, comm=group)
        finished(case, u, r, writer=group.rank == 0)
        if group.rank == 0:
            print(f"group {g + 1}/{groups}: {run_name(case, u)} done in {r.wall_s:.0f} s "
                  f"({i + 1}/{len(mine)} of its runs)", flush=True)
    group.Free()
    world.Barrier()  # every group's runs are written
    return packing


def _run_decomposed(scene, beds, todo, cache, out, jobs, finished) -> dict:
    """Settle the beds on rank 0 (a serial DEM run), then run `todo` one after the
    other, each decomposed over all ranks; returns the beds' packing figures."""
    comm = MPI.COMM_WORLD
    packing = _settle_on_root(scene, beds, cache)
    bar = (Progress(_simulated(scene, todo), f"{len(todo)} coupled runs on {comm.size} ranks")
           if comm.rank == 0 else None)
    for case, u in todo:
        bed = settled_bed(scene, case, cache)
        finished(case, u, run_inflow(scene, case, bed, u, out, report=bar and bar.add))
    if bar is not None:
        bar.close()
    return packing


def write_case_csv(path: Path, runs: list[RunResult]) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["inflow_m_s", "gradient_mean_Pa_m", "gradient_std_Pa_m",
                    "band_gradient_mean_Pa_m", "band_gradient_std_Pa_m", "expansion_mean",
                    "samples", "wall_s"])
        for r in sorted(runs, key=lambda r: r.inflow):
            exp = sum(r.expansion) / len(r.expansion) if r.expansion else float("nan")
            w.writerow([r.inflow, r.mean, r.std, r.band_mean, r.band_std, exp,
                        len(r.gradients), r.wall_s])


def write_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        path.write_text("")
        return
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def table2(rows: list[dict]) -> list[dict]:
    """Table 2: per resolved diameter eps (bed), eps_b (bulk) and N, beside the paper."""
    out = []
    for r in rows:
        if r["scale"] > 1.0 + 1e-12:
            continue
        ref = TABLE2.get(round(r["diameter"], 6), (None, None, None))
        out.append({"d_mm": r["diameter"] * 1e3, "eps": r["eps_bed"], "eps_b": r["eps_bulk"],
                    "N": r["n"], "paper_eps": ref[0], "paper_eps_b": ref[1], "paper_N": ref[2]})
    return out


def table3(rows: list[dict]) -> list[dict]:
    """Table 3: per coarse grain N^f = s^3 N and T/T^CGM (when the resolved run of d_f
    is in the same study), of the wall times and of the CPU times (the robust one on
    a shared machine or a pool of runs)."""
    resolved = {round(r["diameter"], 6): r for r in rows if r["scale"] <= 1.0 + 1e-12}
    out = []
    for r in rows:
        if r["scale"] <= 1.0 + 1e-12:
            continue
        fine = resolved.get(round(r["fine_diameter"], 6))
        ref = TABLE3.get(round(r["fine_diameter"], 6), (None, None))
        out.append({"d_f_mm": r["fine_diameter"] * 1e3, "d_c_mm": r["diameter"] * 1e3,
                    "s": r["scale"], "N_f": round(r["scale"] ** 3 * r["n"]),
                    "T_over_T_cgm": fine["wall_s"] / r["wall_s"] if fine else None,
                    "T_over_T_cgm_cpu": (fine["cpu_s"] / r["cpu_s"]
                                         if fine and fine["cpu_s"] and r["cpu_s"] else None),
                    "paper_N_f": ref[0], "paper_T_over_T_cgm": ref[1]})
    return out
