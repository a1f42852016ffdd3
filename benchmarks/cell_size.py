"""The coupled bed's errors against the gas cell size, centroid deposition against the
exchange smoothed over two particle diameters (gas.filter_diameters = 2).

Scene: the sub-box of benchmarks/time_vs_error.py (0.08 x 0.16 x 0.08 m, Table 1's
4 mm beads resolved, s = 1, bed 0.08 m; inflows 0.5, 0.8, 1.25, 1.6 x Eq. 34's
lift-off, 0.3 s each, sampled after 0.1 s), with 3, 5, 10 and 20 gas cells across
(6.7, 4, 2 and 1 d). Centroid deposition runs where it may (cells no smaller than
the contact cut-off, 4.4 mm: 3, 5 and 10 across); the smoothed exchange on every
grid (with --kernel C other than 2: L = C d on 10 and 20 across only); --finest runs
it on 40 cells across alone (d / 2, the packed 0.5 x run only:
128,000 cells). Errors as in time_vs_error (gasgrain.analysis): the packed runs'
in-bed gradient against Ergun (Eq. 33), every lifted run's drop per height against
the bed's weight (Eq. 34), the lift-off velocity against Eq. 34's. The frozen bed's
counterpart, the same grids of cells on a block of the settled 6 mm bed, is
tests/coupling/test_cell_size_independence.py.
With --coarse-grain, the coarse grain's own error instead: s = 1, 1.5, 2 and 3 (d_f =
4 mm) on one grid finer than the largest coarse particle (10 cells across, 8 mm) and
one kernel (L = 12 mm = d_c at s = 3, so that every case sees the same gas
resolution), beside the same scales on the default grid (3 across, centroid).
Writes benchmarks/results/cell_size.json (cell_size_finest.json,
cell_size_coarse_grain.json; _quick with --quick).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from benchmarks.time_vs_error import derived_errors, run_points

HERE = Path(__file__).resolve().parent
CENTROID_ACROSS, SMOOTHED_ACROSS = (3, 5, 10), (3, 5, 10, 20)


def grid(across: int) -> dict:
    return {"vessel": {"cells": [across, 2 * across, across]}}


def sweeps(finest: bool, c: float) -> list[tuple[str, str, tuple, dict]]:
    """The grids; c: the smoothing length in diameters (gas.filter_diameters)."""
    kernel = {"gas": {"filter_diameters": c}}
    if finest:
        return [("smoothed", f"40 cells across, L = {c:g} d, packed run only", (1.0,),
                 {**grid(40), **kernel, "cases": {"inflow": [0.5]}})]
    out = [("centroid", f"{n} cells across", (1.0,), grid(n)) for n in CENTROID_ACROSS
           if c == 2.0]
    return out + [("smoothed", f"{n} cells across, L = {c:g} d", (1.0,), {**grid(n), **kernel})
                  for n in SMOOTHED_ACROSS if n >= 10 or c == 2.0]


SCALES = (1.0, 1.5, 2.0, 3.0)
SAME_KERNEL = {"filter_length": 0.012}


def coarse_grain_sweeps() -> list[tuple[str, str, tuple, dict]]:
    return [("centroid", "3 cells across", SCALES, grid(3)),
            ("smoothed", "10 cells across, L = 12 mm", SCALES, {**grid(10), "gas": SAME_KERNEL})]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="0.05 s runs at two inflows")
    ap.add_argument("--finest", action="store_true", help="40 cells across (d / 2) alone")
    ap.add_argument("--kernel", type=float, default=2.0, metavar="C",
                    help="the smoothing length in diameters (default 2; otherwise only the "
                         "grids of 10 and 20 cells across run)")
    ap.add_argument("--coarse-grain", action="store_true",
                    help="the coarse grain's error on one fine grid and kernel")
    args = ap.parse_args()
    points = run_points(coarse_grain_sweeps() if args.coarse_grain
                        else sweeps(args.finest, args.kernel), args.quick)
    derived_errors(points)  # the lift-off against the s = 1 run of the same grid and kernel
    pct = lambda v: "-" if v is None else f"{100 * v:+.1f} %"  # noqa: E731
    for p in points:
        st = p["settings"]
        print(f"{p['sweep']:9s} s = {st['s']:g}, {st['cells'][0]:3d} across "
              f"({st['cell_over_d_f']:.2f} d_f): "
              f"Ergun {pct(p['ergun'])}, plateau {pct(p['plateau'])}, lift-off "
              f"{pct(p['liftoff_eq34'])} (against s = 1 on this grid: "
              f"{pct(p['liftoff_resolved_same_settings'])}), {p['run_s']:.0f} s")
    name = "cell_size" + ("_coarse_grain" if args.coarse_grain else "") + \
        ("" if args.kernel == 2.0 else f"_L{args.kernel:g}d") + \
        ("_finest" if args.finest else "") + ("_quick" if args.quick else "")
    path = HERE / "results" / f"{name}.json"
    path.write_text(json.dumps({"doc": __doc__, "quick": args.quick, "points": points},
                               indent=1))


if __name__ == "__main__":
    main()
