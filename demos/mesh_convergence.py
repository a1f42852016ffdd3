# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

"""Mesh convergence of the gas solver: the error/order table and a log-log plot."""

# # Mesh convergence of the gas solver
#
# Does the volume-averaged gas solver (`fem_gas`) converge at the rates its
# elements promise, where the gas fraction and the drag vary in space as they do
# in a bed? A manufactured solution answers it: pick smooth fields, derive the
# source that makes them exact, and measure the error on a sequence of meshes.
#
# ```
# python demos/mesh_convergence.py [--quick] [--discretisation taylor-hood|equal-order]
#        [--tet] [--sizes 2 4 6 8] [-o results/mesh_convergence]
# ```
#
# Taylor-Hood on hexahedra takes about 11 s on meshes of 2-8 cells per edge,
# `--quick` (2-4 cells) about 3 s; equal order about 17 s (4-16 cells) and 5 s
# (4-12).
#
# ## The manufactured problem
#
# On the unit cube the gas fraction and the drag coefficient are
#
# $$
# \varepsilon = 0.7 + 0.2 \cos(\pi x) \cos(\pi y) \cos(\pi z) \in [0.5, 0.9],
# \qquad \beta = 10\,(1 + x),
# $$
#
# and the exact velocity and pressure
#
# $$
# \mathbf u = \frac{\nabla \times \mathbf A}{\varepsilon}, \quad
# \mathbf A = \tfrac12 \left(\sin\pi y \sin\pi z,\; \sin\pi z \sin\pi x,\;
# \sin\pi x \sin\pi y\right), \qquad p = \cos(\pi x) \sin(\pi y) \sin(\pi z),
# $$
#
# so that $\nabla \cdot (\varepsilon \mathbf u) = 0$ holds exactly. The momentum
# source
#
# $$
# \mathbf f = \rho \nabla \cdot (\varepsilon\, \mathbf u \otimes \mathbf u)
# + \varepsilon \nabla p - \nabla \cdot (\varepsilon\, \boldsymbol\tau)
# + \beta \mathbf u, \qquad
# \boldsymbol\tau = \eta \left(\nabla \mathbf u + \nabla \mathbf u^T\right),
# $$
#
# ($\rho = \eta = 1$) is derived symbolically with UFL
# (`fem_gas.manufactured`). The velocity is prescribed on the inlet and the walls,
# the exact traction on the outlet. On each mesh the solver runs to steady state
# and measures $\|\mathbf u - \mathbf u_h\|_{L^2}$,
# $|\mathbf u - \mathbf u_h|_{H^1}$ and $\|p - p_h\|_{L^2}$; the observed order
# between meshes $h_1 > h_2$ is
#
# $$
# r = \frac{\log(e_1 / e_2)}{\log(h_1 / h_2)}.
# $$
#
# ## Your own study
#
# This script is `fem_gas.manufactured.manufactured_study` plus printing;
# underneath, `fem_gas.convergence.run_study(meshes, solve)` takes any iterable of
# meshes (e.g. `fem_gas.read_msh(path)` over your gmsh files) and a function
# `solve(mesh)` that returns (number of unknowns, {error name: value});
# `errors_against(u_h, p_h, u, p)` measures the errors against exact fields given
# as UFL expressions. The result prints a table (`.table()`) and draws the plot
# (`.plot(path)`).

# +
from __future__ import annotations

import argparse
import json
from pathlib import Path

import dolfinx_solver  # noqa: F401  (before dolfinx)
from mpi4py import MPI

from fem_gas.manufactured import manufactured_study

#: the orders the elements promise for a smooth solution
THEORY = {"taylor-hood": {"u L2": 3, "u H1": 2, "p L2": 2},
          "equal-order": {"u L2": 2, "u H1": 1, "p L2": 1}}
#: cells per edge of the unit cube, one entry per mesh: (discretisation, --quick)
SIZES = {("taylor-hood", False): [2, 4, 6, 8], ("equal-order", False): [4, 8, 12, 16],
         ("taylor-hood", True): [2, 3, 4], ("equal-order", True): [4, 8, 12]}
# -

# Taylor-Hood (P2/P1 on tetrahedra, Q2/Q1 on hexahedra) is the default; the
# stabilised equal-order pair (P1/P1, Q1/Q1 with PSPG/SUPG) is what the
# fluidised-bed scene uses by default, for its cost. On tetrahedra (gmsh's
# unstructured cube) `--quick` uses 2, 4 and 6 cells for Taylor-Hood: 2-4 are too
# coarse there for an order.


def sizes_for(discretisation: str, tet: bool, quick: bool) -> list[int]:
    if discretisation == "taylor-hood" and tet and quick:
        return [2, 4, 6]
    return SIZES[discretisation, quick]


def report(study, discretisation: str, tet: bool, output: Path) -> None:
    cells = "tetrahedra" if tet else "hexahedra"
    print("\n" + study.table())
    print("theoretical orders: " + ", ".join(f"{k} {v}" for k, v in
                                            THEORY[discretisation].items()))
    if MPI.COMM_WORLD.rank == 0:
        output.mkdir(parents=True, exist_ok=True)
        stem = f"{discretisation}_{'tet' if tet else 'hex'}"
        study.plot(output / f"{stem}.png", f"{discretisation}, {cells}")
        (output / f"{stem}.json").write_text(json.dumps(
            {"h": study.h, "dofs": study.dofs, "errors": study.errors,
             "orders": {k: study.orders(k).tolist() for k in study.errors}}, indent=2))
        print(f"wrote {output}/{stem}.png and .json")


# ## The checks
#
# The orders are checked on the last pair of meshes, within 0.15 of the theory on
# the default meshes and within 0.2 on the `--quick` ones, which are coarser and
# not yet quite asymptotic (measured on the last pair, `--quick`: 2.88, 1.92 on
# hexahedra, 3.17, 2.06 on tetrahedra for $u$ in $L^2$ and $H^1$; default
# meshes: 2.99, 2.00 and 3.01, 1.89).
#
# * Taylor-Hood: $u$ in $L^2$ order 3, in $H^1$ order 2. The pressure may converge
#   faster than its order 2 on these meshes (superconvergence; measured 2.3 on
#   hexahedra, 2.8 on tetrahedra), so for $p$ only the lower side is checked.
# * Equal order: $u$ in $H^1$ order 1 (measured 1.03 and 1.06). Its velocity $L^2$
#   order is 1.8-1.9, not 2: the residual of linear elements lacks most of the
#   viscous term, which PSPG turns into an $O(\tau)$ error where $\varepsilon$
#   varies; checked as $> 1.5$. The pressure order climbs towards 1 from below on
#   these meshes (1.45 and 1.50 on the last default pair, 1.16 and 1.34 on the
#   `--quick` one): checked as $> 1 - $ tolerance.
#
# With your own `--sizes` the table and the plot are written, and nothing is
# asserted.


def check(study, discretisation: str, tolerance: float) -> None:
    last = {name: float(study.orders(name)[-1]) for name in study.errors}
    theory = THEORY[discretisation]
    if discretisation == "taylor-hood":
        assert abs(last["u L2"] - theory["u L2"]) <= tolerance, last
        assert abs(last["u H1"] - theory["u H1"]) <= tolerance, last
        assert last["p L2"] >= theory["p L2"] - tolerance, last
    else:
        assert abs(last["u H1"] - theory["u H1"]) <= tolerance, last
        assert last["u L2"] > 1.5, last
        assert last["p L2"] > theory["p L2"] - tolerance, last
    if MPI.COMM_WORLD.rank == 0:
        print(f"checks passed: orders on the last mesh pair within {tolerance:g} of "
              f"theory ({', '.join(f'{k} {v:.2f}' for k, v in last.items())})")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--discretisation", default="taylor-hood", choices=sorted(THEORY))
    ap.add_argument("--tet", action="store_true", help="tetrahedra instead of hexahedra")
    ap.add_argument("--quick", action="store_true", help="coarser meshes (tests)")
    ap.add_argument("--sizes", type=int, nargs="+", default=None,
                    help="cells per edge of the unit cube, one per mesh (no checks)")
    ap.add_argument("-o", "--output", type=Path, default=Path("results/mesh_convergence"))
    args = ap.parse_args()
    sizes = args.sizes or sizes_for(args.discretisation, args.tet, args.quick)
    say = print if MPI.COMM_WORLD.rank == 0 else (lambda *a, **k: None)
    say(f"manufactured problem, {args.discretisation} on "
        f"{'tetrahedra' if args.tet else 'hexahedra'}, meshes {sizes}")
    study = manufactured_study(args.discretisation, not args.tet, sizes,
                               log=lambda line: say(line, flush=True))
    if MPI.COMM_WORLD.rank == 0:
        report(study, args.discretisation, args.tet, args.output)
    if args.sizes is None:
        check(study, args.discretisation, 0.2 if args.quick else 0.15)
    if MPI.COMM_WORLD.rank == 0:
        print("RESULT " + json.dumps({"sizes": sizes, "ranks": MPI.COMM_WORLD.size,
                                      "orders": {k: study.orders(k).tolist()
                                                 for k in study.errors}}))
