# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

"""The paper's fluidised bed from its scene file, through gasgrain's Python API."""

# # The fluidised bed: a study from a scene file
#
# The main job of gasgrain: a box of particles with gas blown up through its
# base at a series of inflow velocities, packed at first, fluidised above
# lift-off; the bed's pressure gradient against Ergun's law below lift-off and
# against the bed's weight above it. This is what
#
# ```
# gasgrain run demos/scenes/fluidised_bed.toml
# ```
#
# runs. This tutorial runs the same study from Python, step by step:
#
# ```
# python demos/fluidised_bed.py [--quick] [-o DIR] [--cache results/checkpoints] [--jobs N]
#        [--set section.key=value ...]
# mpiexec -n 2 python -m mpi4py demos/fluidised_bed.py [--quick]
# ```
#
# Without `--quick` it is the shipped scene as it stands (two cases, five inflows
# of 0.4 s each): 22 min on a 2-core AMD EPYC VM shared with other jobs, settling
# the bed included (`gasgrain run` took 8 min 38 s on a 2-core x86-64 VM
# with the settled bed in the cache). `--quick` runs a small version: one case, a
# box of half the height, two inflows of 0.06 s; about 1 min on 2 cores.
# Serially the runs go side by side to `--jobs` processes (default: the cores);
# under `mpiexec` each run is decomposed over the ranks, one after another.

# +
from __future__ import annotations

import argparse
import json
from pathlib import Path

from mpi4py import MPI

from gasgrain.cli import fresh_folder, print_summary
from gasgrain.correlations import ergun_gradient
from gasgrain.paper import TABLE2
from gasgrain.scene import load
from gasgrain.study import run_study

SCENE = Path(__file__).resolve().parent / "scenes" / "fluidised_bed.toml"
# -

# ## The scene
#
# A scene is a TOML file, validated against one schema before any work starts
# (every key, unit and default: `gasgrain schema`). The shipped one is the
# paper's bed:
#
# * `[vessel]`: the box $0.102 \times 0.306 \times 0.102$ m ($y$ up) and the gas
#   grid, $10 \times 30 \times 10$ hexahedra of 10.2 mm; the particles are
#   rain-filled to two thirds of the height and settled once per particle size
#   (a checkpoint kept in the cache folder and reused by every inflow);
# * `[particles]`, `[contact]`: Table 1, $\rho_p = 1000$ kg/m³, a linear spring
#   $k = 10^4$ N/m, restitution 0.5, friction 0.1;
# * `[gas]`: air ($\rho_g = 1.2$ kg/m³, $\eta = 1.8 \times 10^{-5}$ Pa s), Di Felice
#   drag, a gas step of 2 ms, no-slip side walls; the gas force on each particle
#   is held over each gas step where that step is short against the particles'
#   drag response time (`hold_forces = "auto"`);
# * `[scene] study = "demo"`: the preset of cases and inflows, a resolved 6 mm bed
#   and a coarse grain ($d_f = 4$ mm drag in 6 mm particles, $s = 1.5$), inflows of
#   0.4-2.0 m/s, 0.4 s per run sampled after 0.15 s. `study = "full"` is the
#   paper's whole matrix (about 135 core-hours).
#
# `load(path, overrides)` reads and validates it; each override is a
# `section.key=value` string, exactly as `gasgrain run --set` takes it. `--quick`
# overrides the box to half its height (0.153 m, 15 gas cells up: the same cells
# and the same cross-section, about 5,300 particles instead of 11,000), keeps the
# resolved 6 mm case alone, and runs two inflows, 0.6 m/s (packed) and 2.0 m/s
# (about 1.5 times lift-off), for 0.06 s sampled after 0.03 s.

QUICK = ["vessel.size=[0.102, 0.153, 0.102]", "vessel.cells=[10, 15, 10]",
         "cases.resolved=[0.006]", "cases.coarse_grain=[]", "cases.inflow=[0.6, 2.0]",
         "cases.duration=0.06", "cases.sample_after=0.03", "output.snapshot=false"]


def scene_for(quick: bool, overrides: list[str]) -> dict:
    return load(SCENE, (QUICK if quick else []) + overrides)


# ## The measures
#
# Each run samples, every 10 ms after `sample_after`, two pressure gradients
# (`gasgrain.fluidised_bed`):
#
# * the bed's pressure drop per settled bed height $H$, less the gas column's
#   weight,
#
#   $$
#   G = \frac{(p_\text{inlet} - p_\text{outlet}) - \rho_g g Y}{H}
#   \qquad (Y \text{ the box height}),
#   $$
#
#   the global balance that carries the bed;
# * the in-bed slope: a least-squares fit of the pressure between 15 % and 85 % of
#   $H$, less $\rho_g g$, the local gradient that Ergun's law describes.
#
# Both are set against the paper's Eq. 33-34, written with the bed's void
# fraction $\varepsilon_v = 1 - \varepsilon_b$, $\varepsilon_b$ the bulk packing
# fraction of the settled bed (the paper prints packing fractions where the void
# fractions belong). Ergun (Eq. 33), for the superficial velocity $U$:
#
# $$
# -\frac{dp}{dy} = 150 \frac{\eta (1 - \varepsilon_v)^2 U}{\varepsilon_v^3 d^2}
# + 1.75 \frac{\rho_g (1 - \varepsilon_v) U^2}{\varepsilon_v^3 d},
# $$
#
# and the lift-off line (Eq. 34), whose premise is that the pressure drop of a
# fluidised bed carries the bed's buoyant weight per unit height and area:
#
# $$
# -\frac{dp}{dy} = (1 - \varepsilon_v)(\rho_p - \rho_g)\, g .
# $$
#
# Their intersection is the predicted lift-off velocity. Each run falls in one
# regime: *packed* if the particles' mean height rose by at most 1 %;
# *fluidised* if it rose more and the walls carry under 5 % of the bed's weight;
# *held by the walls* otherwise (in this box an expanded bed slugs into the
# closed top). The packed runs fix a scale $c$ of Ergun's curve; the measured
# lift-off is where $c \times$ Ergun reaches the plateau, the mean $G$ of the
# fluidised runs. Each run's momentum balance over its sampled window,
# $\Delta p\, A = W + \text{wall loads} + M\, dv/dt$, is computed too.

# ## The study
#
# `run_study(scene, out, cache, jobs)` is what `gasgrain run` calls: it settles
# each bed once (or takes it from `cache`), runs every (case, inflow), and writes
# to `out` a CSV and a figure per case (gradient against inflow, with Ergun's
# curve and the lift-off line), `table2.csv`, `table3.csv`, `summary.json` and,
# per run, its samples, checkpoint and snapshot. It returns the summary, one row
# of figures of merit per case (`gasgrain.analysis.analyse_case`).


def study(quick: bool, out: Path | None, cache: Path, jobs: int | None,
          overrides: list[str]) -> dict:
    comm = MPI.COMM_WORLD
    scene = scene_for(quick, overrides)
    name = "fluidised_bed_quick" if quick else "fluidised_bed"
    # a folder that holds an earlier run is never overwritten (out-2, out-3, ...)
    out = comm.bcast(fresh_folder(out or Path("results") / name) if comm.rank == 0 else None)
    if comm.rank == 0:
        print(f"{SCENE.name}{' (--quick)' if quick else ''}: cases "
              f"{scene.cases.resolved} resolved, {scene.cases.coarse_grain} "
              f"coarse grain, inflows {scene.cases.inflow} m/s -> {out}", flush=True)
    summary = run_study(scene, out, cache, jobs)
    if comm.rank == 0:
        print_summary(summary)
        print(f"wrote {out}/summary.json, tables and figures")
    return {"scene": scene, "summary": summary, "out": str(out)}


# The packed runs' in-bed gradients against Ergun, one line per run:


def report(result: dict) -> None:
    scene = result["scene"]
    rho_g, eta = scene.gas.density, scene.gas.viscosity
    for row in result["summary"]["cases"]:
        print(f"\n{row['case']}: eps = {row['eps_bed']:.3f}, eps_b = {row['eps_bulk']:.3f}, "
              f"void fraction 1 - eps_b = {row['void']:.3f}, N = {row['n']}; "
              f"Eq. 34 line {row['liftoff_gradient']:.0f} Pa/m")
        for k, u in enumerate(row["inflow"]):
            ergun = ergun_gradient(row["void"], u, row["fine_diameter"], rho_g, eta)
            print(f"  U = {u:3.1f} m/s  {row['regime'][k]:28s} in-bed "
                  f"{row['band_gradient_mean'][k]:6.0f} Pa/m (Ergun {ergun:6.0f}), G "
                  f"{row['gradient_mean'][k]:6.0f} Pa/m, expansion "
                  f"{100 * row['expansion'][k]:+5.1f} %, momentum balance "
                  f"{100 * row['momentum_balance_error'][k]:+5.2f} %")


# ## The checks
#
# *Packing.* The settled bed's fractions within $\pm 0.02$ of Table 2's 6 mm values
# (0.619, 0.587), the project's acceptance band. Measured: 0.627 and 0.604 in the
# paper's box, 0.621 and 0.596 in the half-height box of `--quick`.
#
# *Packed runs against Ergun.* The in-bed gradient of the packed runs, on average
# over them, within 10 % of Eq. 33, the project's acceptance band: the gas grid is
# 1.7 particle diameters and the drag law is Di Felice's, not Ergun's, so agreement
# to the digit is not expected. Measured: $-0.06$ % (6 mm) and $-0.3$ % (coarse
# grain) in the shipped scene; $-3.4$ % in the half-height box at 0.6 m/s.
#
# *Momentum balance of the packed runs.* The gas drop plus what the floor and walls
# carry equals the bed's weight within 1 %: the residual is the buoyancy ($\rho_g /
# \rho_p = 0.12$ %) and the sampling. Measured: $-0.06$ % to $+0.05$ % in the
# shipped scene; $-0.11$ % at 0.6 m/s in `--quick` (the floor carries 80 % of the
# weight there).
#
# *Lift-off, `--quick`.* The 2.0 m/s run must leave the packed regime (its mean
# height rose by more than 1 %; measured: 12 % on average over its samples, in 0.06
# s), so the bed lifts between the two inflows, and Eq. 33-34's lift-off (1.30 m/s
# for this bed) must lie between them. Its plateau is not checked: in 0.06 s the
# lifting bed still accelerates as one plug, and the gas carries that too (measured:
# $G$ 22 % above the weight, of which 24 % the bed's acceleration; the momentum
# balance with it closes to $-2.1$ % over the three samples of the short window).
#
# *Lift-off and plateau, full study.* For each case the plateau of the fluidised
# runs within 10 % of Eq. 34 and the measured lift-off within 15 % of the Ergun/Eq.
# 34 intersection, the project's acceptance bands (measured: plateau $-9.4$ % and
# $-6.4$ %, most of it the bed's own deceleration over the short window, $-7.6$ %
# and $-4.7$ % of the weight; lift-off $-0.4$ % and $+1.3$ %), and the momentum
# balance of each fluidised run, with that deceleration, closed within 1 %
# (measured: $-0.08$ % and $+0.05$ %). The runs held by the lid are not checked: the
# lid's push, not the gas, sets their pressure drop.
#
# The checks are written for the shipped scene and its `--quick` version; with
# `--set` overrides they still run, and an inflow series without a packed and a
# lifted run fails them by name.

def check(result: dict, quick: bool) -> None:
    for row in result["summary"]["cases"]:
        ref = TABLE2.get(round(row["diameter"], 6))  # the settled particles' size
        if ref is not None:
            eps, eps_b, _ = ref
            assert abs(row["eps_bed"] - eps) <= 0.02 and abs(row["eps_bulk"] - eps_b) <= 0.02, row
        packed = [k for k, r in enumerate(row["regime"]) if r == "packed"]
        assert packed, f"{row['case']}: no packed run"
        assert abs(row["ergun_error_prelift"]) < 0.10, row["ergun_error_prelift"]
        for k in packed:
            assert abs(row["momentum_balance_error"][k]) < 0.01, row["momentum_balance_error"]
        lo, hi = row["liftoff_bracket"] or (None, None)
        assert lo is not None and lo < row["liftoff_ergun_eq34"] < hi, row["liftoff_bracket"]
        if not quick:
            assert row["plateau_error"] is not None and abs(row["plateau_error"]) < 0.10, row
            assert row["liftoff_error"] is not None and abs(row["liftoff_error"]) < 0.15, row
            for k, r in enumerate(row["regime"]):
                if r == "fluidised":
                    assert abs(row["momentum_balance_error"][k]) < 0.01, row
    print("checks passed: packing (Table 2), packed runs against Ergun, momentum balance, "
          "lift-off between the packed and lifted runs"
          + ("" if quick else ", plateau against Eq. 34, measured lift-off"))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="half-height box, one case, two short inflows (tests)")
    ap.add_argument("-o", "--output", type=Path, default=None,
                    help="output folder (default results/fluidised_bed[_quick])")
    ap.add_argument("--cache", type=Path, default=Path("results/checkpoints"),
                    help="where settled beds are kept and reused")
    ap.add_argument("--jobs", type=int, default=None, help="runs in parallel (serial only)")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE", help="override a scene value, as gasgrain run --set")
    args = ap.parse_args()
    result = study(args.quick, args.output, args.cache, args.jobs, args.overrides)
    if MPI.COMM_WORLD.rank == 0:
        report(result)
        check(result, args.quick)
        rows = [{k: row[k] for k in ("case", "n", "eps_bed", "eps_bulk", "inflow", "regime",
                                     "ergun_error_prelift", "momentum_balance_error",
                                     "plateau_error", "liftoff_measured", "liftoff_error",
                                     "liftoff_ergun_eq34", "liftoff_bracket", "wall_s")}
                for row in result["summary"]["cases"]]
        print("RESULT " + json.dumps({"ranks": MPI.COMM_WORLD.size, "out": result["out"],
                                      "cases": rows}))
