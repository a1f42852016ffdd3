"""Gas time-step cost: wall time per step, split into assembly and linear solve.

Scene: the paper's box 0.102 x 0.306 x 0.102 m as hexahedra, 10 x 30 x 10 cells
(10.2 mm) and 2x refined (20 x 60 x 20); 1 m/s superficial inflow through a packed
lower two thirds (eps = 0.413, the 6 mm bed's bulk void fraction; beta from Ergun's
equation for 6 mm spheres, so the bed's pressure gradient is Ergun's), free gas
above, weakly imposed no-slip walls, do-nothing outlet; dt = 1 ms. Each case runs in
its own process (serial, or under mpiexec -n 2); the first step (symbolic set-up,
first factorisation) is timed separately from the mean of the following steps.
Also: error against run time of the discretisations on the manufactured problem.
Writes benchmarks/results/gas_step.json.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
ETA, RHO, D, EPS, U = 1.8e-5, 1.2, 0.006, 0.413, 1.0
CASES = [  # (name, cells, discretisation, solver, ranks, steps)
    ("paper grid, equal order, LU", (10, 30, 10), "equal-order", "direct", 1, 12),
    ("paper grid, equal order, lagged LU", (10, 30, 10), "equal-order", "lagged", 1, 21),
    ("paper grid, equal order, lagged LU", (10, 30, 10), "equal-order", "lagged", 2, 21),
    ("paper grid, equal order, ILU", (10, 30, 10), "equal-order", "ilu", 1, 21),
    ("paper grid, equal order, ILU", (10, 30, 10), "equal-order", "ilu", 2, 21),
    ("paper grid, Taylor-Hood, LU", (10, 30, 10), "taylor-hood", "direct", 1, 3),
    ("refined grid, equal order, lagged LU", (20, 60, 20), "equal-order", "lagged", 1, 11),
    ("refined grid, equal order, lagged LU", (20, 60, 20), "equal-order", "lagged", 2, 11),
    ("refined grid, equal order, ILU", (20, 60, 20), "equal-order", "ilu", 1, 11),
    ("refined grid, equal order, ILU", (20, 60, 20), "equal-order", "ilu", 2, 11),
]


def worker(cells, discretisation, solver_kind, steps) -> dict:
    import dolfinx_solver  # noqa: F401
    import numpy as np

    from fem_gas import GasProperties, GasSolver, Inlet, Wall, box_mesh
    from fem_gas.solver_options import DIRECT, ILU, LAGGED_LU

    ergun = (150 * ETA * (1 - EPS) ** 2 * U / (EPS ** 3 * D ** 2)
             + 1.75 * RHO * (1 - EPS) * U ** 2 / (EPS ** 3 * D))
    beta = ergun * EPS ** 2 / U
    gm = box_mesh(cells=tuple(cells))
    opts, every = {"direct": (DIRECT, 1), "lagged": (LAGGED_LU, 10),
                   "ilu": (ILU, 1)}[solver_kind]
    s = GasSolver(gm, GasProperties(RHO, ETA), {"inlet": Inlet((0, U, 0)), "outlet": "outlet",
                                                "walls": Wall(weak=True)},
                  discretisation=discretisation, petsc_options=opts, refactor_every=every)
    bed = lambda x: x[1] < 2.0 / 3.0 * 0.306  # noqa: E731
    s.set_fields(eps=lambda x: np.where(bed(x), EPS, 1.0), beta=lambda x: np.where(bed(x), beta, 0.0))
    t0 = time.perf_counter()
    s.step(1e-3)
    first = time.perf_counter() - t0
    a0, s0 = s.timing.assemble_s, s.timing.solve_s
    t0 = time.perf_counter()
    for _ in range(steps - 1):
        s.step(1e-3)
    n = steps - 1
    dofs = 3 * s.V.dofmap.index_map.size_global + s.Q.dofmap.index_map.size_global
    return dict(dofs=dofs, first_step_s=first, step_s=(time.perf_counter() - t0) / n,
                assemble_s=(s.timing.assemble_s - a0) / n, solve_s=(s.timing.solve_s - s0) / n,
                krylov_iterations_per_step=s.timing.iterations / s.timing.steps)


def run_case(cells, discretisation, solver_kind, ranks, steps) -> dict:
    cmd = [sys.executable, "-m", "benchmarks.gas_step", "--worker",
           json.dumps([cells, discretisation, solver_kind, steps])]
    if ranks > 1:
        cmd = [str(Path(sys.executable).with_name("mpiexec")), "-n", str(ranks)] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=1800)
    if out.returncode != 0:
        raise RuntimeError(out.stderr[-3000:])
    return json.loads(next(l for l in out.stdout.splitlines() if l.startswith("{")))


def tradeoff() -> list:
    """Errors and solve time per mesh on the manufactured problem (hexahedra)."""
    import dolfinx_solver  # noqa: F401

    from fem_gas.manufactured import manufactured_study

    rows = []
    for disc, sizes in (("taylor-hood", (2, 4, 6, 8)), ("equal-order", (4, 8, 12, 16))):
        times = []
        t_last = [time.perf_counter()]

        def log(_line):
            now = time.perf_counter()
            times.append(now - t_last[0])
            t_last[0] = now

        study = manufactured_study(disc, True, sizes, log=log)
        for i, n in enumerate(sizes):
            rows.append(dict(discretisation=disc, cells_per_edge=n, dofs=study.dofs[i],
                             solve_s=times[i], **{k: v[i] for k, v in study.errors.items()}))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        result = worker(*json.loads(args.worker))
        from mpi4py import MPI

        if MPI.COMM_WORLD.rank == 0:
            print(json.dumps(result), flush=True)
        return
    results = []
    for name, cells, disc, kind, ranks, steps in CASES:
        r = run_case(cells, disc, kind, ranks, steps)
        r.update(case=name, cells=cells, discretisation=disc, solver=kind, ranks=ranks)
        results.append(r)
        print(f"{name:40s} {ranks} rank(s) {r['dofs']:7d} unknowns: {r['step_s']:.3f} s/step "
              f"(assemble {r['assemble_s']:.3f}, solve {r['solve_s']:.3f}; "
              f"first step {r['first_step_s']:.2f} s)", flush=True)
    rows = tradeoff()
    for row in rows:
        print(f"  {row['discretisation']:12s} n={row['cells_per_edge']:2d} {row['dofs']:6d} "
              f"unknowns {row['solve_s']:6.2f} s  u L2 {row['u L2']:.3e}  p L2 {row['p L2']:.3e}")
    out = HERE / "results" / "gas_step.json"
    out.write_text(json.dumps(dict(cases=results, manufactured_tradeoff=rows), indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
