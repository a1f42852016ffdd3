"""gasgrain's command line:

  gasgrain run SCENE.toml [--set section.key=value ...] [-o DIR] [--jobs N]
                             (a kind = "bed" scene: one run, any vessel)
  gasgrain run SCENE.toml --plan  (the runs and their projected cost; runs nothing)
  gasgrain run --resume DIR  (carry on a stopped or killed run in its folder)
  mpiexec -n N gasgrain run SCENE.toml [--ranks-per-run k]  (each run decomposed over
                             k ranks, default N; N/k runs side by side)
  gasgrain mesh KIND [--param value ...] -o FILE.msh   (KIND: box, cylinder, spouted,
                             silo; `gasgrain mesh KIND --help` lists its parameters)
  gasgrain schema            (the scene keys, units and defaults, as Markdown)
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import os
import re
import sys
from pathlib import Path

from gasgrain.scene import SceneError, load, schema_markdown
from gasgrain.scene_model import StudyScene


def _launcher_rank() -> int:
    """This process's rank as mpiexec's launcher tells it (0 without mpiexec)."""
    return int(os.environ.get("PMI_RANK", os.environ.get("OMPI_COMM_WORLD_RANK", "0")))


def folder_problem(path: Path, what: str) -> str | None:
    """Why `path` cannot be a folder to write in, or None. Tried by making it (and a
    file in it) and taking away what the trial made: nothing is left behind."""
    if path.exists() and not path.is_dir():
        return f"{what} {path} is a file, not a folder; give a folder (new or existing)"
    made = [p for p in [path, *path.parents] if not p.exists()]
    probe = path / ".gasgrain-write-test"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe.write_bytes(b"")
    except OSError as e:
        return (f"{what} {path} cannot be written ({e.strerror or e}); give a folder you "
                f"can write to")
    finally:
        if probe.is_file():
            probe.unlink()
        for p in made:  # deepest first
            if p.is_dir():
                p.rmdir()
    return None


def fresh_folder(path: Path) -> Path:
    """path itself when it is new or empty, else path-2, path-3, ...: an earlier run's
    output is never overwritten."""
    if not path.exists() or not any(path.iterdir()):
        return path
    k = 2
    while (candidate := path.with_name(f"{path.name}-{k}")).exists():
        k += 1
    return candidate


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="gasgrain", description="coupled gas-grain simulator")
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene file")
    run.add_argument("scene", type=Path, nargs="?", help="the scene file")
    run.add_argument("--resume", type=Path, default=None, metavar="DIR",
                     help="carry on the run in DIR (a folder `gasgrain run` wrote) from its "
                     "finished runs and checkpoints")
    run.add_argument("--set", dest="overrides", action="append", default=[],
                     metavar="KEY=VALUE", help="override a scene value, e.g. study=full "
                     "or gas.gas_dt=1e-3 (repeatable)")
    run.add_argument("-o", "--output", type=Path, default=None,
                     help="output folder (default results/<scene name>)")
    run.add_argument("--jobs", type=int, default=None,
                     help="runs in parallel (default: the number of cores)")
    run.add_argument("--cache", type=Path, default=Path("results/checkpoints"),
                     help="where settled beds are kept and reused")
    run.add_argument("--ranks-per-run", type=int, default=None, metavar="K",
                     help="under mpiexec -n N: each run decomposed over K ranks, N/K runs "
                     "side by side (default: every run over all N ranks)")
    run.add_argument("--plan", action="store_true",
                     help="print the runs, their particles, DEM and gas steps and projected "
                     "core-hours (from a few steps timed here), and run nothing")
    sub.add_parser("schema", help="print the scene schema (Markdown)")
    add_mesh_commands(sub)
    args = ap.parse_args(argv)
    try:
        return _command(args)
    except KeyboardInterrupt:  # Ctrl-C: no traceback, and the way on
        if _launcher_rank() == 0:
            print("\ngasgrain: interrupted. A run keeps its last checkpoint: `gasgrain run "
                  "--resume FOLDER` (the folder named above) goes on from it", file=sys.stderr,
                  flush=True)
        mpi = sys.modules.get("mpi4py.MPI")
        if mpi is not None and mpi.COMM_WORLD.size > 1:  # ranks left in a collective
            mpi.COMM_WORLD.Abort(130)
        return 130


def _command(args) -> int:
    if args.command == "schema":
        print(schema_markdown(), end="")
        return 0
    if args.command == "mesh":
        return write_mesh(args)
    if (args.scene is None) == (args.resume is None):
        print("gasgrain run: give a scene file, or --resume DIR (not both)", file=sys.stderr)
        return 2
    if args.jobs is not None and args.jobs < 1:
        print(f"gasgrain run: --jobs {args.jobs}: give the number of runs side by side, "
              f"1 or more (default: the number of cores)", file=sys.stderr)
        return 2
    if args.resume is not None and (args.overrides or args.output):
        print("gasgrain run --resume: the folder's own scene is used; --set and -o do "
              "not apply", file=sys.stderr)
        return 2
    scene = None
    if args.scene is not None:
        try:
            scene = load(args.scene, args.overrides)
        except SceneError as e:  # before MPI starts: under mpiexec, rank 0 alone says so
            if _launcher_rank() == 0:
                print(f"gasgrain: {e}", file=sys.stderr)
            return 2
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    if (scene is not None and not isinstance(scene, StudyScene)) or (
            args.resume is not None and _bed_folder(args.resume)):
        from gasgrain.bed.command import run_bed_command

        return run_bed_command(args, scene, comm)
    if args.plan:
        return _plan(args, scene, comm)
    k = args.ranks_per_run
    if k is not None and (k < 1 or comm.size % k):
        if comm.rank == 0:
            print(f"gasgrain run: --ranks-per-run {k} must be a divisor of the {comm.size} "
                  f"MPI rank(s) (mpiexec -n N with N a multiple of {max(k, 1)}, e.g. "
                  f"mpiexec -n {2 * max(k, 1)})", file=sys.stderr)
        return 2
    if comm.size > 1:  # an uncaught error on one rank stops all (none waits for it)
        sys.excepthook = lambda *info: (sys.__excepthook__(*info), comm.Abort(1))
    if comm.size > 1 and args.jobs not in (None, 1):
        if comm.rank == 0:
            print(f"gasgrain run: under mpiexec each run is decomposed over the {comm.size} "
                  f"ranks and the runs go one after another; --jobs does not apply "
                  f"(leave it out, or run without mpiexec to run them side by side)",
                  file=sys.stderr)
        return 2
    say = print if comm.rank == 0 else (lambda *a, **k: None)
    out, problem = run_folders(args, comm)
    if problem:
        say(f"gasgrain run: {problem}", file=sys.stderr)
        return 2
    from coupling.loop import CouplingError
    from dem_core import InstabilityError
    from fem_gas.solver import GasSolveError
    from gasgrain.checkpoint import CheckpointError
    from gasgrain.study import NotAStudyFolder
    try:
        out, summary = _study(args, scene, out, comm, say)
    except NotAStudyFolder as e:  # every rank has it (rank 0's verdict)
        say(f"gasgrain: {e}", file=sys.stderr)
        return 2
    except (CheckpointError, InstabilityError, CouplingError, GasSolveError) as e:
        stopped = "" if isinstance(e, CheckpointError) else "a run stopped: "
        if comm.size == 1:
            print(f"gasgrain: {stopped}{e}", file=sys.stderr)
            return 2
        # met on one rank only, perhaps: the others may be waiting for it, so stop them all
        from gasgrain.mpi_stop import stop_every_rank

        stop_every_rank(comm, f"gasgrain (rank {comm.rank}): {stopped}{e}", 2)
    if comm.rank == 0:
        print_summary(summary)
        print(f"wrote {out}/summary.json, tables, figures and snapshots")
    return 0


def _bed_folder(folder: Path) -> bool:
    """A bed scene's run or sweep folder (its scene.json of kind = "bed", or sweep.json)."""
    if (folder / "sweep.json").is_file():
        return True
    try:
        return json.loads((folder / "scene.json").read_text())["scene"]["kind"] == "bed"
    except (OSError, ValueError, KeyError, TypeError):
        return False


def run_folders(args, comm) -> tuple[Path | None, str | None]:
    """The new study's folder (None on resume), picked by rank 0 for all ranks, and
    why it, the resumed one or the cache cannot be written in, if so."""
    out, problem = None, None
    if comm.rank == 0:
        problem = folder_problem(args.cache, "--cache")
        if problem is None and args.resume is None:
            wanted = args.output or Path("results") / args.scene.stem
            problem = folder_problem(wanted, "-o")
            if problem is None:
                out = fresh_folder(wanted)
                problem = folder_problem(out, "-o")
        elif problem is None and args.resume.is_dir():  # a missing one: NotAStudyFolder
            problem = folder_problem(args.resume, "--resume")
    return comm.bcast((out, problem))


def _plan(args, scene: StudyScene | None, comm) -> int:
    if scene is None or comm.size > 1:
        print("gasgrain run --plan: give a scene file and run it without mpiexec (it "
              "measures serial rates; a decomposed run costs them / its efficiency)",
              file=sys.stderr)
        return 2
    from coupling.loop import CouplingError
    from dem_core import InstabilityError
    from fem_gas.solver import GasSolveError
    from gasgrain.plan import plan_rows, print_plan

    print(f"gasgrain: planning {args.scene} ({scene.scene.study} study): timing a few "
          f"coupled steps of each case ...", flush=True)
    try:
        rows = plan_rows(scene, args.cache)
    except (InstabilityError, CouplingError, GasSolveError) as e:
        print(f"gasgrain run --plan: a timed step stopped: {e}", file=sys.stderr)
        return 2
    print_plan(rows, args.jobs or os.cpu_count() or 1)
    return 0


def _study(args, scene: StudyScene | None, out: Path | None, comm, say) -> tuple[Path, dict]:
    """Run or resume the study of `args` (a new one in `out`); returns its folder and
    summary."""
    from gasgrain.study import resume_study, run_study

    if args.resume is not None:
        say(f"gasgrain: resuming {args.resume}", flush=True)
        return args.resume, resume_study(args.resume, args.cache, args.jobs, args.ranks_per_run)
    k = args.ranks_per_run or comm.size
    ranks = (f", each run on {k} MPI rank(s), {comm.size // k} side by side" if k < comm.size
             else f", each run on {comm.size} MPI ranks" if comm.size > 1 else "")
    say(f"gasgrain: {args.scene} ({scene.scene.study} study{ranks}) -> {out}",
        flush=True)
    return out, run_study(scene, out, args.cache, args.jobs, args.ranks_per_run)


def add_mesh_commands(sub) -> None:
    """`gasgrain mesh KIND`: one sub-command per vessel generator, its keyword
    arguments as options (lengths in m; tuples as several numbers)."""
    from meshes import VESSELS

    mesh = sub.add_parser("mesh", help="write a vessel mesh (gmsh .msh, named boundaries)")
    kinds = mesh.add_subparsers(dest="kind", required=True)
    for kind, make in VESSELS.items():
        p = kinds.add_parser(kind, help=(make.__doc__ or "").splitlines()[0])
        for name, par in inspect.signature(make).parameters.items():
            if name == "path":
                continue
            default = par.default
            if isinstance(default, bool):
                p.add_argument(f"--{name}", type=lambda s: s.lower() in ("1", "true", "yes"),
                               default=default, help=f"(default {default})")
            elif isinstance(default, tuple):
                p.add_argument(f"--{name}", type=type(default[0]), nargs=len(default),
                               default=default, help=f"(default {' '.join(map(str, default))})")
            else:  # None: an optional length, set by the generator when left out
                p.add_argument(f"--{name}", type=float if default is None else type(default),
                               default=default, help=f"(default {default})")
        p.add_argument("-o", "--output", type=Path, required=True, help="the .msh to write")


def write_mesh(args) -> int:
    from fem_gas.mesh_io import gmsh_session
    from gasgrain.scene_checks import MAX_CELLS
    from meshes import VESSELS
    from meshes.estimate import estimated_cells

    make = VESSELS[args.kind]
    kwargs = {k: getattr(args, k) for k in inspect.signature(make).parameters if k != "path"}
    if args.output.suffix != ".msh":
        print(f"gasgrain mesh: -o {args.output}: write a gmsh .msh file", file=sys.stderr)
        return 2
    numbers = [(k, x) for k, v in kwargs.items() if not isinstance(v, bool)
               for x in (v if isinstance(v, (tuple, list)) else (v,)) if x is not None]
    bad = next(((k, x) for k, x in numbers if not math.isfinite(x)), None)
    if bad is not None:
        print(f"gasgrain mesh {args.kind}: --{bad[0]} {bad[1]}: give a finite number",
              file=sys.stderr)
        return 2
    if (n := estimated_cells(args.kind, kwargs)) > MAX_CELLS:
        print(f"gasgrain mesh {args.kind}: ~{n:.2g} cells, beyond the {MAX_CELLS:.0e} one run "
              f"can hold; raise the mesh size (--h, or fewer --cells) or shrink the vessel",
              file=sys.stderr)
        return 2
    try:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        if args.output.is_dir() or not os.access(args.output.parent, os.W_OK):
            raise OSError("not a file this process can write")
    except OSError as e:
        print(f"gasgrain mesh: -o {args.output}: {e.strerror or e}; give a writable .msh path",
              file=sys.stderr)
        return 2
    try:
        with gmsh_session():
            make(path=args.output, **kwargs)
    except ValueError as e:
        print(f"gasgrain mesh {args.kind}: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # gmsh's own errors are plain Exceptions
        print(f"gasgrain mesh {args.kind}: gmsh: {str(e)[:300]}", file=sys.stderr)
        return 2
    print(f"wrote {args.output}")
    return 0


def print_summary(summary: dict) -> None:
    def fmt(v, spec: str) -> str:  # a dash, as wide as the number, where there is none
        return format(v, spec) if v is not None else "-".rjust(int(re.match(r"\+?(\d+)", spec)[1]))
    print(f"\n{'case':24s} {'N':>7s} {'eps_b':>6s} {'Ergun err':>9s} {'plateau err':>11s} "
          f"{'runs':>4s} {'U_lift':>6s} {'between':>9s} {'Eq.34':>6s} {'Wen-Yu':>6s} "
          f"{'all lifted: plateau':>19s} {'U_lift':>6s} {'wall s':>7s}")
    for r in summary["cases"]:
        print(f"{r['case']:24s} {r['n']:7d} {r['eps_bulk']:6.3f} "
              f"{fmt(r['ergun_error_prelift'], '+9.1%')} {fmt(r['plateau_error'], '+11.1%')} "
              f"{len(r['fluidised_inflows']):4d} {fmt(r['liftoff_measured'], '6.2f')} "
              f"{'-' if r['liftoff_bracket'] is None else '%.1f-%.1f' % tuple(r['liftoff_bracket']):>9s} "
              f"{r['liftoff_ergun_eq34']:6.2f} {r['liftoff_wen_yu']:6.2f} "
              f"{fmt(r['plateau_error_all_lifted'], '+19.1%')} "
              f"{fmt(r['liftoff_measured_all_lifted'], '6.2f')} {r['wall_s']:7.0f}")
    if summary["table3"]:
        print("Table 3: " + json.dumps(summary["table3"]))


if __name__ == "__main__":
    sys.exit(main())
