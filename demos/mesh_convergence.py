"""Mesh convergence of the gas solver: the error/order table and a log-log plot.

# The study
We solve a manufactured problem (fem_gas.manufactured): on the unit cube the gas
fraction eps = 0.7 + 0.2 cos(pi x) cos(pi y) cos(pi z) varies between 0.5 and 0.9,
the drag coefficient beta = 10 (1 + x) is non-zero, and

    u = curl(A) / eps    (so that div(eps u) = 0),     p = cos(pi x) sin(pi y) sin(pi z).

The momentum source that makes (u, p) exact is derived symbolically with UFL; the
velocity is prescribed on inlet and walls, the exact traction on the outlet. On each
mesh we solve to steady state and measure ||u - u_h||_L2, |u - u_h|_H1 and
||p - p_h||_L2; the observed order between meshes h1 > h2 is log(e1/e2)/log(h1/h2).

# Your own study
This script is `fem_gas.manufactured.manufactured_study` plus printing; underneath,
`fem_gas.convergence.run_study(meshes, solve)` takes any iterable of meshes (e.g.
`fem_gas.read_msh(path)` over your gmsh files) and a function `solve(mesh)` that
returns (number of unknowns, {error name: value}); `errors_against(u_h, p_h, u, p)`
measures the errors against exact fields given as UFL expressions. The result prints
a table (`.table()`) and draws the plot (`.plot(path)`).

Run: `python demos/mesh_convergence.py [--discretisation taylor-hood|equal-order]
[--tet] [--sizes 2 4 6 8] [-o results/mesh_convergence]`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import dolfinx_solver  # noqa: F401  (before dolfinx)

from fem_gas.manufactured import manufactured_study

THEORY = {"taylor-hood": {"u L2": 3, "u H1": 2, "p L2": 2},
          "equal-order": {"u L2": 2, "u H1": 1, "p L2": 1}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--discretisation", default="taylor-hood", choices=sorted(THEORY))
    ap.add_argument("--tet", action="store_true", help="tetrahedra instead of hexahedra")
    ap.add_argument("--sizes", type=int, nargs="+", default=None,
                    help="cells per edge of the unit cube, one per mesh")
    ap.add_argument("-o", "--output", type=Path, default=Path("results/mesh_convergence"))
    args = ap.parse_args()
    sizes = args.sizes or ([2, 4, 6, 8] if args.discretisation == "taylor-hood"
                           else [4, 8, 12, 16])

    cells = "tetrahedra" if args.tet else "hexahedra"
    print(f"manufactured problem, {args.discretisation} on {cells}, meshes {sizes}")
    study = manufactured_study(args.discretisation, not args.tet, sizes,
                               log=lambda line: print(line, flush=True))
    print("\n" + study.table())
    print("theoretical orders: " + ", ".join(f"{k} {v}" for k, v in
                                            THEORY[args.discretisation].items()))
    args.output.mkdir(parents=True, exist_ok=True)
    stem = f"{args.discretisation}_{'tet' if args.tet else 'hex'}"
    study.plot(args.output / f"{stem}.png", f"{args.discretisation}, {cells}")
    (args.output / f"{stem}.json").write_text(json.dumps(
        {"h": study.h, "dofs": study.dofs, "errors": study.errors,
         "orders": {k: study.orders(k).tolist() for k in study.errors}}, indent=2))
    print(f"wrote {args.output}/{stem}.png and .json")


if __name__ == "__main__":
    main()
