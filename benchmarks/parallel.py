"""Parallel speedup on 2 ranks: the DEM alone and a coupled run.

Scenes:
  dense3    the settled dense 3 mm bed of dem_throughput.py (83,000 spheres, six plane
            walls, mu = 0.1, dt = t_c/20, skin 0.1 d) decomposed over the paper's
            10 x 30 x 10 gas grid cut in slabs along x; a fixed number of DEM steps;
  coupled6  the demo's settled 6 mm bed (demos/scenes/fluidised_bed.toml, 11,172
            spheres) with gas entering at 1.6 m/s (above lift-off), 150 gas steps
            (0.3 s from rest: the bed lifts off and bubbles) of the scene's solver
            (GMRES + block ILU(0), 2 ms steps of 196 DEM steps).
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

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SCENE = ROOT / "demos" / "scenes" / "fluidised_bed.toml"
CACHE = ROOT / "results" / "checkpoints"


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


def dense3(steps: int) -> dict:
    import dolfinx_solver  # noqa: F401
    from mpi4py import MPI

    from benchmarks.dem_throughput import BOX_HI, BOX_LO, DENSITY, LAW, dense_bed
    from dem_core import Simulation
    from dem_core.parallel import DistributedSimulation
    from fem_gas.mesh_io import box_mesh

    comm = MPI.COMM_WORLD
    x, v = dense_bed(0.003, 83000, settle_s=0.15)  # cached by dem_throughput
    part = _partition(box_mesh(tuple(BOX_HI), (10, 30, 10), comm=comm, slab_axis=0))
    sim = (Simulation(LAW, skin=3e-4) if part is None
           else DistributedSimulation(part, LAW, skin=3e-4))
    sim.add_box(BOX_LO, BOX_HI)
    if part is None:
        sim.add_particles(x, 0.0015, DENSITY, v)
    else:
        sim.add_particles(x, 0.0015, DENSITY, v, replicated=True)
    sim.step(0)
    wall = _timed(sim, lambda: sim.step(steps), comm)
    return dict(n=len(x), steps=steps, wall_s=wall, **_dem_parts(sim, comm))


def _dem_parts(sim, comm) -> dict:
    from mpi4py import MPI

    timing = getattr(sim, "timing", {"halo_s": 0.0, "redistribute_s": 0.0})
    return {k: comm.allreduce(v, op=MPI.MAX) for k, v in timing.items()} | {
        "migrated": comm.allreduce(getattr(sim, "migrated", 0), op=MPI.SUM),
        "owned_per_rank": comm.allgather(sim.n_particles)}


def coupled6(steps: int, inflow: float = 1.6) -> dict:
    import dolfinx_solver  # noqa: F401
    from mpi4py import MPI

    from coupling import CoupledSimulation
    from gasgrain import scene as scenes
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import (dem_dt, _gas_solver, gas_dt_for, gas_mesh, new_simulation,
                                        settled_bed)

    comm = MPI.COMM_WORLD
    scene, case = scenes.load(SCENE), Case(0.006, 0.006)
    if comm.rank == 0:
        settled_bed(scene, case, CACHE)  # settles once (serially) if not cached
    comm.Barrier()
    bed = settled_bed(scene, case, CACHE)
    gm = gas_mesh(scene)
    part = _partition(gm)
    sim = new_simulation(scene, case, part)
    g = scene["gas"]
    sim.enable_gas(g["drag"], g["density"], g["viscosity"])
    if part is None:
        sim.add_particles(bed["x"], bed["r"], scene["particles"]["density"])
    else:
        sim.add_particles(bed["x"], bed["r"], scene["particles"]["density"], replicated=True)
    sim.set_contact_history(bed["history"])
    sim.dt = dem_dt(scene, sim)
    run = CoupledSimulation(sim, _gas_solver(scene, inflow, gm),
                            gas_dt=gas_dt_for(scene, case, bed))
    run.step(2)  # the first LU factorisation and list builds, untimed
    before = dict(vars(run.timing))
    wall = _timed(run, lambda: run.step(steps), comm)
    phases = {k: comm.allreduce(getattr(run.timing, k) - before[k], op=MPI.MAX)
              for k in ("dem_s", "exchange_s", "gas_s")}
    return dict(n=len(bed["x"]), gas_steps=steps, dem_steps_per_gas_step=run.coupling_interval,
                inflow=inflow, wall_s=wall, **phases, **_dem_parts(sim, comm))


WORKERS = {"dense3": dense3, "coupled6": coupled6}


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
    ap.add_argument("--scenes", nargs="+", default=["dense3", "coupled6"])
    args = ap.parse_args()
    if args.worker:
        from mpi4py import MPI

        result = WORKERS[args.worker](args.steps)
        if MPI.COMM_WORLD.rank == 0:
            print("RESULT " + json.dumps(result))
        return
    steps = {"dense3": 1000, "coupled6": 150}  # coupled6: 0.3 s, the bed lifts and bubbles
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
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
