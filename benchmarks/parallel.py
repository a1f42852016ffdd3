"""Parallel speedup on 2 ranks: the DEM alone and a coupled run.

Scenes:
  dense3    the settled dense 3 mm bed of dem_throughput.py (83,000 spheres, six plane
            walls, mu = 0.1, dt = t_c/20, skin 0.1 d) decomposed over the paper's
            10 x 30 x 10 gas grid cut in slabs along x; a fixed number of DEM steps;
  dense2    the same for dem_throughput's dense 2 mm bed (the settled 4 mm bed halved
            and tiled, 306,936 spheres);
  coupled6  the demo's settled 6 mm bed (demos/scenes/fluidised_bed.toml, 11,172
            spheres) with gas entering at 1.6 m/s (above lift-off), 150 gas steps
            (0.3 s from rest: the bed lifts off and bubbles) of the scene's solver
            (GMRES + block ILU(0), 2 ms steps of 196 DEM steps);
  coupled2  the resolved 2 mm bed of Table 3 (coarse_grain_speedup's tiled timing bed,
            306,936 spheres) at 0.4 m/s (packed), 3 gas steps (6 ms) after one
            untimed: its seconds per simulated second;
  coupled2_tc10  the same at a DEM step of t_c/10 (contact.dt_fraction = 10) instead
            of the default t_c/20.
The serial run is the plain serial code (Simulation), the 2-rank run
DistributedSimulation under mpiexec; each in its own process, interleaved, best of
--repeats. Where the 2-rank time goes: the halo (ghost refresh), the redistributions
(migration, ghost choice, list rebuild by ids), the gas solve, the exchange. Results:
benchmarks/results/parallel.json.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SCENE = ROOT / "demos" / "scenes" / "fluidised_bed.toml"
CACHE = ROOT / "results" / "checkpoints"
WORK = HERE / "work" / "parallel"  # the coupled runs' folders


def _timed(sim_or_run, advance, comm) -> float:
    from mpi4py import MPI

    comm.Barrier()
    t0 = MPI.Wtime()
    advance()
    comm.Barrier()
    return MPI.Wtime() - t0


def _partition(gm):
    from coupling.partition import MeshPartition

    return MeshPartition(gm) if gm.mesh.comm.size > 1 else None


def _dense(steps: int, x: np.ndarray, v: np.ndarray, d: float) -> dict:
    """`steps` DEM steps of the bed (x, v) of diameter d in the paper's box."""
    import dolfinx_solver  # noqa: F401
    from mpi4py import MPI

    from benchmarks.dem_throughput import BOX_HI, BOX_LO, DENSITY, LAW
    from dem_core import Simulation
    from dem_core.parallel import DistributedSimulation
    from fem_gas.mesh_io import box_mesh

    comm = MPI.COMM_WORLD
    part = _partition(box_mesh(tuple(BOX_HI), (10, 30, 10), comm=comm, slab_axis=0))
    sim = (Simulation(LAW, skin=0.1 * d) if part is None
           else DistributedSimulation(part, LAW, skin=0.1 * d))
    sim.add_box(BOX_LO, BOX_HI)
    if part is None:
        sim.add_particles(x, 0.5 * d, DENSITY, v)
    else:
        sim.add_particles(x, 0.5 * d, DENSITY, v, replicated=True)
    sim.step(0)
    wall = _timed(sim, lambda: sim.step(steps), comm)
    return dict(n=len(x), steps=steps, wall_s=wall, **_dem_parts(sim, comm))


def dense3(steps: int) -> dict:
    from benchmarks.dem_throughput import dense_bed

    return _dense(steps, *dense_bed(0.003, 83000, settle_s=0.15), 0.003)  # cached by dem_throughput


def dense2(steps: int) -> dict:
    from benchmarks.dem_throughput import dense2_bed

    return _dense(steps, *dense2_bed(), 0.002)


def _dem_parts(sim, comm) -> dict:
    from mpi4py import MPI

    timing = getattr(sim, "timing", {"halo_s": 0.0, "redistribute_s": 0.0})
    return {k: comm.allreduce(v, op=MPI.MAX) for k, v in timing.items()} | {
        "migrated": comm.allreduce(getattr(sim, "migrated", 0), op=MPI.SUM),
        "owned_per_rank": comm.allgather(sim.n_particles)}


def coupled(steps: int, case, inflow: float, warmup: int, tiled: bool = False,
            overrides=()) -> dict:
    """`steps` gas steps of the fluidised-bed scene's coupled run of `case` from its
    settled bed (tiled: coarse_grain_speedup's 2 mm timing bed, built from the settled
    4 mm bed), after `warmup` untimed steps (list builds, the first preconditioner)."""
    import dolfinx_solver  # noqa: F401
    from mpi4py import MPI

    from benchmarks.coarse_grain_speedup import tiled_bed
    from gasgrain import scene as scenes
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import coupled_start, settled_bed

    comm = MPI.COMM_WORLD
    base = scenes.load(SCENE)  # the bed is settled (and cached) with the scene's own settings
    settled = Case(0.004, 0.004) if tiled else case
    if comm.rank == 0:
        settled_bed(base, settled, CACHE)  # settles once (serially) if not cached
    comm.Barrier()
    bed = settled_bed(base, settled, CACHE)
    if tiled:
        bed = tiled_bed(bed, base.vessel.size)
    scene = scenes.load(SCENE, list(overrides))
    folder = WORK / f"coupled_{comm.size}"
    started = coupled_start(scene, case, bed, inflow, folder, comm)
    sim, run = started.sim, started.coupled
    gas_dt = run.gas_dt
    run.step(warmup)
    before = dict(vars(run.timing))
    wall = _timed(run, lambda: run.step(steps), comm)
    phases = {k: comm.allreduce(getattr(run.timing, k) - before[k], op=MPI.MAX)
              for k in ("dem_s", "exchange_s", "gas_s")}
    return dict(n=len(bed["x"]), gas_steps=steps, dem_steps_per_gas_step=run.coupling_interval,
                dem_dt=sim.dt, gas_dt=gas_dt, hold_forces=sim.gas_forces_held,
                inflow=inflow, wall_s=wall,
                seconds_per_simulated_s=wall / (steps * gas_dt), **phases,
                **_dem_parts(sim, comm))


def coupled6(steps: int) -> dict:
    from gasgrain.cases import Case

    return coupled(steps, Case(0.006, 0.006), 1.6, warmup=2)


def coupled2(steps: int, overrides=()) -> dict:
    from gasgrain.cases import Case

    return coupled(steps, Case(0.002, 0.002), 0.4, warmup=1, tiled=True, overrides=overrides)


WORKERS = {"dense3": dense3, "dense2": dense2, "coupled6": coupled6, "coupled2": coupled2,
           "coupled2_tc10": lambda steps: coupled2(steps, ["contact.dt_fraction=10"])}


def launch(scene: str, ranks: int, steps: int) -> dict:
    cmd = [sys.executable, "-m", "benchmarks.parallel", "--worker", scene, "--steps", str(steps)]
    if ranks > 1:
        cmd = [str(Path(sys.executable).with_name("mpiexec")), "-n", str(ranks)] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=False)
    if out.returncode:
        raise RuntimeError(f"{scene} on {ranks} ranks failed:\n{out.stderr[-3000:]}")
    line = next(s for s in out.stdout.splitlines() if s.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", choices=sorted(WORKERS))
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--scenes", nargs="+", default=["dense3", "coupled6"],
                    choices=sorted(WORKERS))
    args = ap.parse_args()
    if args.worker:
        from mpi4py import MPI

        result = WORKERS[args.worker](args.steps)
        if MPI.COMM_WORLD.rank == 0:
            print("RESULT " + json.dumps(result))
        return
    # coupled6: 0.3 s, the bed lifts and bubbles; coupled2: 6 ms of a packed bed
    steps = {"dense3": 1000, "dense2": 500, "coupled6": 150, "coupled2": 3, "coupled2_tc10": 3}
    results = []
    for scene in args.scenes:
        n = args.steps or steps[scene]
        runs = {1: [], 2: []}
        for _ in range(args.repeats):  # interleaved: both see the same machine load
            for ranks in (1, 2):
                runs[ranks].append(launch(scene, ranks, n))
                print(f"{scene} ranks={ranks}: {runs[ranks][-1]['wall_s']:.2f} s", flush=True)
        serial, parallel = (min(runs[r], key=lambda r_: r_["wall_s"]) for r in (1, 2))
        results.append(dict(scene=scene, serial=serial, parallel=parallel,
                            speedup=serial["wall_s"] / parallel["wall_s"],
                            all_wall_s={r: [x["wall_s"] for x in runs[r]] for r in runs}))
        print(f"{scene}: speedup on 2 ranks {results[-1]['speedup']:.2f}", flush=True)
    out = HERE / "results" / "parallel.json"
    done = {r["scene"] for r in results}  # rows of scenes not run now are kept
    kept = [r for r in json.loads(out.read_text()) if r["scene"] not in done] \
        if out.exists() else []
    out.write_text(json.dumps(kept + results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
