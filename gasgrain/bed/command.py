"""`gasgrain run` for bed scenes: one run, or a sweep of runs, in its folder; the
errors a run can meet answered in one line (exit 2)."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from gasgrain.cli import run_folders
from gasgrain.scene_schema import SceneError


def run_bed_command(args, scene, comm) -> int:
    from gasgrain.bed.sweep import BedSweep

    say = print if comm.rank == 0 else (lambda *a, **k: None)
    resuming = scene is None
    sweep = isinstance(scene, BedSweep) or (resuming and (args.resume / "sweep.json").is_file())
    unsupported = [flag for flag, given in (
        ("--plan", args.plan), ("--ranks-per-run", args.ranks_per_run),
        ("--jobs", args.jobs is not None and not sweep)) if given]
    if unsupported:
        say(f"gasgrain run: {', '.join(unsupported)} apply to the fluidised-bed study (and "
            f"--jobs to a bed scene's sweep); a bed scene is one run (under mpiexec, "
            f"decomposed over all ranks)", file=sys.stderr)
        return 2
    if comm.size > 1 and sweep and args.jobs not in (None, 1):
        say("gasgrain run: under mpiexec a sweep's runs go one after another, each over all "
            "ranks; --jobs does not apply", file=sys.stderr)
        return 2
    out, problem = run_folders(args, comm)
    if problem:
        say(f"gasgrain run: {problem}", file=sys.stderr)
        return 2
    if resuming:
        out = args.resume
        what = "sweep.json" if sweep else "scene.json"
        try:
            scene = BedSweep.read(out) if sweep else _saved_run(out)
        except (OSError, ValueError, KeyError, TypeError, SceneError) as e:
            say(f"gasgrain: {out}/{what} cannot be resumed: {e}", file=sys.stderr)
            return 2
        if not sweep and (out / "summary.json").is_file():
            say(f"gasgrain: the run in {out} has finished (summary.json); nothing to resume",
                file=sys.stderr)
            return 0
    if comm.size > 1:
        sys.excepthook = lambda *info: (sys.__excepthook__(*info), comm.Abort(1))
    ranks = f", {comm.size} MPI ranks" if comm.size > 1 else ""
    if sweep:
        say(f"gasgrain: {scene.name} (a sweep of {len(scene.runs)} bed runs{ranks}) -> {out}",
            flush=True)
        return _stopped_or(lambda: _sweep(scene, out, args, comm, say), out, comm, gas=True)
    say(f"gasgrain: {args.scene or 'resuming'} (bed scene{ranks}) -> {out}", flush=True)
    from gasgrain.bed.run import BedRun
    try:
        bed = BedRun(scene, out, comm, say, cache=args.cache)
    except SceneError as e:  # found when the vessel is meshed: every rank has it
        say(f"gasgrain: {e}", file=sys.stderr)
        return 2
    if comm.rank == 0 and not resuming:
        (out / "scene.json").write_text(json.dumps(scene.as_dict(), indent=1))
    return _stopped_or(lambda: _report(bed.run(), out, comm), out, comm,
                       gas=bed.gas_mesh is not None)


def _saved_run(out):
    """The scene of the bed run in `out`, read again from the tables its scene.json keeps."""
    from gasgrain.bed.scene import read_bed_scene

    data = json.loads((out / "scene.json").read_text())
    if "source" not in data:
        raise SceneError("it keeps no source tables (a run of an older gasgrain): run the "
                         "scene again")
    scene = read_bed_scene(data["source"], Path(data["base"]))
    scene.scene.name = data["scene"]["name"]
    return scene


def _sweep(sweep, out, args, comm, say) -> int:
    from gasgrain.bed.sweep import run_sweep

    run_sweep(sweep, out, args.cache, args.jobs or os.cpu_count() or 1, comm, say)
    if sweep.study is not None and comm.rank == 0:
        from gasgrain.bed import fluidisation

        gas = sweep.runs[0][2].gas
        lines = fluidisation.write(fluidisation.analyse(sweep, out), out,
                                   f"{sweep.name}: fluidisation", gas.density, gas.viscosity)
        print("\n".join([f"{sweep.name}: fluidisation study"] + lines))
        say(f"wrote {out}/study.json, study.csv, study.png, sweep.csv and a folder per run")
    else:
        say(f"wrote {out}/sweep.csv and a folder per run")
    return 0


def _stopped_or(work, out, comm, gas: bool) -> int:
    """work(), or one line for the errors that stop a run."""
    from dem_core import InstabilityError
    from gasgrain.bed.rain import FillError
    from gasgrain.checkpoint import CheckpointError
    stops = (InstabilityError, FillError, SceneError, CheckpointError)
    if gas:  # (a DEM-only serial run imports nothing of the gas stack)
        from coupling.loop import CouplingError
        from fem_gas.solver import GasSolveError
        stops += (CouplingError, GasSolveError)
    try:
        return work()
    except stops as e:
        kept = (f"; {out}/probes.csv holds the series up to there"
                if (out / "probes.csv").is_file() else "")
        stopped = "" if isinstance(e, CheckpointError) else "the run stopped: "
        message = (f"gasgrain{f' (rank {comm.rank})' if comm.size > 1 else ''}: {stopped}"
                   f"{e}{kept if stopped else ''}")
        if comm.size > 1:
            from gasgrain.mpi_stop import stop_every_rank

            stop_every_rank(comm, message, 2)
        print(message, file=sys.stderr, flush=True)
        return 2


def _report(summary: dict, out, comm) -> int:
    if comm.rank == 0:
        left = ", ".join(f"{v['count']} left through {g} ({v['mass'] * 1e3:.4g} g)"
                         for g, v in summary["left"].items())
        print(f"{summary['inserted']} particles, {summary['present']} present at the end"
              + (f", {left}" if left else "") + f"; {summary['wall_s']:.0f} s")
        for name, p in summary["probes"].items():
            mean = p["mean_second_half"]
            print(f"  {name}: final {p['final']:.6g}, mean over the second half "
                  + ("-" if mean is None else f"{mean:.6g}"))
        figure = ", probes.png" if summary["probes"] else ""
        print(f"wrote {out}/summary.json, probes.csv{figure}, sections.png, particles.pvd")
    return 0
