"""Run time against error: what each setting of a coupled run buys, on two cases.

Fluidised bed (gasgrain.study, one serial worker): a sub-box of the paper's bed,
0.08 x 0.16 x 0.08 m (20 x 40 x 20 fine diameters), rain-filled to half its height
(bed 0.08 m, so an expanded bed has room below the lid), Table 1's particles and
contacts, fine diameter d_f = 4 mm, gas cells of 26.7 mm (3 x 6 x 3), inflows 0.5,
0.8, 1.25 and 1.6 x Eq. 34's lift-off velocity for d_f at a void fraction of 0.4
(1.0 m/s), 0.3 s each, sampled after 0.1 s. Errors (gasgrain.analysis): the packed
runs' in-bed gradient against Ergun (Eq. 33), the fluidised runs' bed drop per
height against the bed weight (Eq. 34), the measured lift-off velocity against
Eq. 34's and against the resolved (s = 1) run's.
Knobs: coarse-grain scale s in {1, 1.5, 2, 3, 4} at the defaults; s = 6 (24 mm)
needs a box over 4 d_c wide (the packing measure keeps 2 d from the walls), so
s = 1, 3, 4, 6 also run in a 0.12 x 0.24 x 0.12 m box with 30 mm cells (its coarse
grain against the resolved run of that box, and against the sub-box's, which mixes
two boxes); s = 3, 4, 6 there again with the exchange smoothed over one kernel
(L = 24 mm), so that every s sees the same gas resolution. Then one knob at a time at
s = 2: DEM dt t_c/10 and t_c/50 (t_c/20 the default), gas step (so n_c) 1 and 4 ms
(2 ms), 6 and 9 gas cells across (3), the Gidaspow and Beetstra drag laws (Di
Felice), Taylor-Hood gas elements (Q2/Q1, also at s = 1; equal order), the gas
forces held over each gas step instead of re-evaluated at every
DEM step (also at s = 1), and without the pressure-gradient force; t_c/10 and 6
cells across also at s = 1, 9 cells across (8.9 mm, near the demo's 10.2 mm) at
s = 1, 1.5, 2 (t_c/50 at s = 1 would cost ~15 min).
Cost: the wall time of the runs plus that of settling the bed once (the settling
always runs at t_c/20; a study pays it once per bed).
Falling particle (demos/falling_particle.py): one-way, the DEM's velocity against
Eq. 30's RK4 solution (largest relative error over 1.5 s) at dt in {3e-6, 3e-5,
3e-4} s, fine and s = 3, and at 3e-6 s with the drag held over 2 and 4 ms; two-way, the terminal velocity against the far field in
an upflow at U = v_t against the ODE's v_t, at 3, 5, 7 cells across and gas steps of
2 and 4 ms.
Contact (benchmarks/contact_rebound.py): the rebound of a head-on impact against the
law's e at t_c/10, t_c/20, t_c/50, priced by the DEM step of the settled 6 mm bed.
Cost growth: benchmarks/cost_growth.py.
Writes benchmarks/results/time_vs_error.json and results/time_vs_error_<error>.png.
"""

from __future__ import annotations

import argparse
import copy
import json
import shutil
import time
import warnings
from pathlib import Path

import numpy as np

from benchmarks import pareto

HERE = Path(__file__).resolve().parent
WORK = HERE / "work" / "time_vs_error"
CACHE = HERE / "work" / "checkpoints"
D_F = 0.004
U_LIFT = 1.0  # Eq. 34 for d_f = 4 mm at void 0.4 (gasgrain.correlations), m/s
SCALES = (1.0, 1.5, 2.0, 3.0, 4.0)
#: s = 6 (24 mm) needs a box wider and a bed taller than 4 d_c (the packing measure's
#: wall margins): s = 1, 3, 4, 6 in a 0.12 m box (30 d_f) with 30 mm cells
LARGE_BOX = {"vessel": {"size": [0.12, 0.24, 0.12], "cells": [4, 8, 4]}}
BASE = {"vessel": {"size": [0.08, 0.16, 0.08], "cells": [3, 6, 3], "fill_fraction": 0.5},
        "output": {"snapshot": False, "checkpoint_every": 10.0},
        # the sweep's reference re-evaluates the gas forces (its held variant is a knob)
        "gas": {"hold_forces": False},
        "cases": {"inflow": [round(f * U_LIFT, 3) for f in (0.5, 0.8, 1.25, 1.6)],
                  "duration": 0.3, "sample_after": 0.1}}
BED_ERRORS = {  # point key -> plot title
    "ergun": "packed runs: in-bed gradient vs Ergun (Eq. 33)",
    "plateau": "fluidised runs: bed drop per height vs bed weight (Eq. 34)",
    "liftoff_eq34": "lift-off velocity vs Ergun/Eq. 34",
    "liftoff_resolved_same_settings": "lift-off velocity vs the resolved (s = 1) run "
                                      "with the same other settings",
    "liftoff_resolved": "lift-off velocity vs the resolved run at the defaults",
    "worst": "the largest of the Ergun, plateau and Eq. 34 lift-off errors",
}
TARGETS = (0.02, 0.05, 0.10, 0.20)


def sweeps(quick: bool) -> list[tuple[str, str, tuple, dict]]:
    """(sweep, label, scales, scene overrides): the scale sweep at the defaults, then
    one knob at a time at s = 2 (and at s = 1 where that is affordable)."""
    if quick:
        return [("coarse grain", "defaults", (2.0, 4.0), {}),
                ("DEM dt", "t_c/10", (2.0,), {"contact": {"dt_fraction": 10.0}})]
    out = [("coarse grain", "defaults", SCALES, {}),
           ("coarse grain, 0.12 m box", "0.12 m box", (1.0, 3.0, 4.0, 6.0), LARGE_BOX),
           # the same gas resolution for every s there: one kernel, d_c at s = 6
           ("coarse grain, 0.12 m box", "0.12 m box at L = 24 mm", (3.0, 4.0, 6.0),
            {**LARGE_BOX, "gas": {"filter_length": 0.024}})]
    out += [("DEM dt", "t_c/10", (1.0, 2.0), {"contact": {"dt_fraction": 10.0}}),
            ("DEM dt", "t_c/50", (2.0,), {"contact": {"dt_fraction": 50.0}})]
    out += [("coupling interval", f"gas_dt {1e3 * g:g} ms", (2.0,), {"gas": {"gas_dt": g}})
            for g in (1e-3, 4e-3)]
    out += [("gas cells", "6 cells across", (1.0, 2.0), {"vessel": {"cells": [6, 12, 6]}}),
            ("gas cells", "9 cells across", (1.0, 1.5, 2.0), {"vessel": {"cells": [9, 18, 9]}})]
    out += [("drag law", law, (2.0,), {"gas": {"drag": law}}) for law in ("gidaspow", "beetstra")]
    out += [("gas elements", "Taylor-Hood", (1.0, 2.0), {"gas": {"discretisation": "taylor-hood"}})]
    out += [("gas forces", "held over gas_dt", (1.0, 2.0), {"gas": {"hold_forces": True}}),
            ("gas forces", "no grad p force", (2.0,), {"gas": {"pressure_gradient_force": False}})]
    return out


def scene_for(scales, overrides: dict, quick: bool):
    from gasgrain.scene import validate

    raw = copy.deepcopy(BASE)
    if quick:
        raw["cases"].update(duration=0.05, sample_after=0.02, inflow=[0.5, 1.6])
    for section, keys in overrides.items():
        raw.setdefault(section, {}).update(keys)
    raw["cases"]["resolved"] = [D_F] if 1.0 in scales else []
    raw["cases"]["coarse_grain"] = [[D_F, round(s * D_F, 6)] for s in scales if s != 1.0]
    return validate(raw)


def settings_of(scene, row: dict) -> dict:
    """The knobs of one case as a user sets them, and what they imply (n_c, h/d)."""
    from coupling.policy import coupling_interval_for
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import contact_law

    case = Case(row["diameter"], row["fine_diameter"])
    mass = scene.particles.density * np.pi / 6.0 * case.diameter ** 3
    dt = contact_law(scene, case).contact_time(0.5 * mass) / scene.contact.dt_fraction
    cell = scene.vessel.size[0] / scene.vessel.cells[0]
    return dict(s=case.scale, d_c=case.diameter, d_f=case.fine_diameter,
                dt_fraction=scene.contact.dt_fraction, dem_dt=dt,
                gas_dt=scene.gas.gas_dt,
                n_c=coupling_interval_for(dt, scene.gas.gas_dt),
                cells=scene.vessel.cells, cell_over_d_c=cell / case.diameter,
                cell_over_d_f=cell / case.fine_diameter, drag=scene.gas.drag)


def run_bed(quick: bool, only: set | None = None) -> list[dict]:
    """The points of every sweep (of those labelled in `only`, if given)."""
    return run_points([s for s in sweeps(quick) if only is None or s[1] in only], quick)


def run_points(sweep_list: list[tuple[str, str, tuple, dict]], quick: bool) -> list[dict]:
    """The points of the sweeps (sweep, label, scales, scene overrides) given."""
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import settled_bed
    from gasgrain.study import run_study

    points = []
    for sweep, label, scales, overrides in sweep_list:
        scene = scene_for(scales, overrides, quick)
        out = WORK / f"{sweep}_{label}".replace(" ", "_").replace("/", "")
        shutil.rmtree(out, ignore_errors=True)  # run_study would resume a finished run
        t0 = time.perf_counter()
        summary = run_study(scene, out, CACHE, jobs=1)
        print(f"{sweep} / {label}: {time.perf_counter() - t0:.0f} s", flush=True)
        for row in summary["cases"]:
            settle = settled_bed(scene, Case(row["diameter"], row["fine_diameter"]),
                                 CACHE)["packing"]["settle_wall_s"]
            st = settings_of(scene, row)
            points.append(dict(
                sweep=sweep, config=label,
                label=f"s={st['s']:g}" + ("" if label == "defaults" else f", {label}"),
                settings=st, seconds=row["wall_s"] + settle, run_s=row["wall_s"],
                settle_s=settle, particle_steps=row["particle_steps"], n=row["n"],
                # stored under the names of the earlier results: "plateau" is every
                # lifted run's, "wall_free" the study's headline (fluidised runs only)
                ergun=row["ergun_error_prelift"], plateau=row["plateau_error_all_lifted"],
                liftoff_eq34=row["liftoff_error_all_lifted"],
                plateau_wall_free=row["plateau_error"],
                liftoff_eq34_wall_free=row["liftoff_error"],
                liftoff=row["liftoff_measured_all_lifted"],
                liftoff_wall_free=row["liftoff_measured"],
                liftoff_predicted=row["liftoff_ergun_eq34"],
                liftoff_bracket=row["liftoff_bracket"],
                expansion=row["expansion"], wall_load=row["wall_load"],
                inflow=row["inflow"], fluidised=[r != "packed" for r in row["regime"]]))
    return points


def config_of(p: dict) -> str:
    return p.get("config") or (p["label"].split(", ", 1)[1] if ", " in p["label"] else "defaults")


def derived_errors(points: list[dict]) -> None:
    """Lift-off against the resolved run at the defaults (s = 1, first sweep) and
    against the resolved run with the same other settings (where one ran: the
    coarse-grain error alone); the worst of the three errors against the
    correlations."""
    ref = next((p for p in points if p["sweep"] == "coarse grain"
                and p["settings"]["s"] == 1.0), None)
    same = {config_of(p): p for p in points if p["settings"]["s"] == 1.0}
    ratio = lambda p, r: (None if r is None or r["liftoff"] is None or p is r  # noqa: E731
                          or p["liftoff"] is None else p["liftoff"] / r["liftoff"] - 1.0)
    for p in points:
        p["liftoff_resolved"] = ratio(p, ref)
        p["liftoff_resolved_same_settings"] = ratio(p, same.get(config_of(p)))
        errors = [p[e] for e in ("ergun", "plateau", "liftoff_eq34")]
        p["worst"] = None if None in errors else max(errors, key=abs)


def run_falling(quick: bool) -> list[dict]:
    from demos import falling_particle as fp
    from dem_core import TimeStepWarning

    # a lone particle has no contact to resolve: t_c's warning does not apply
    warnings.simplefilter("ignore", TimeStepWarning)
    times = np.linspace(0.01, 1.5, 60)
    ref = fp.ode_velocity(times)
    points = []
    for dt in ((3e-6,) if quick else (3e-6, 3e-5, 3e-4)):
        for s in (1.0, 3.0):
            t0 = time.perf_counter()
            v = fp.dem_velocity(s, times, dt=dt)
            wall = time.perf_counter() - t0
            points.append(dict(sweep="one-way", label=f"s={s:g}, dt={dt:g}", seconds=wall,
                               settings=dict(s=s, dem_dt=dt),
                               terminal=float(np.abs(v - ref).max() / np.abs(ref).max())))
    for gas_dt in ((2e-3,) if quick else (2e-3, 4e-3)):  # the drag held over a gas step
        t0 = time.perf_counter()
        v = fp.dem_velocity(1.0, times, dt=3e-6, hold_every=round(gas_dt / 3e-6))
        wall = time.perf_counter() - t0
        points.append(dict(sweep="one-way", label=f"dt=3e-06, held over {1e3 * gas_dt:g} ms",
                           seconds=wall, settings=dict(s=1.0, dem_dt=3e-6, held_s=gas_dt),
                           terminal=float(np.abs(v - ref).max() / np.abs(ref).max())))
    for n in ((3,) if quick else (3, 5, 7)):
        for gas_dt in ((4e-3,) if quick else (2e-3, 4e-3)):
            t0 = time.perf_counter()
            r = fp.two_way(n, duration=0.2 if quick else 1.2, gas_dt=gas_dt)
            wall = time.perf_counter() - t0
            points.append(dict(sweep="two-way", label=f"h/d={r['cell_over_d']:.0f}, "
                               f"gas_dt {1e3 * gas_dt:g} ms", seconds=wall,
                               settings=dict(cells_across=n, cell_over_d=r["cell_over_d"],
                                             gas_dt=gas_dt), terminal=r["shift"], detail=r))
    for p in points:
        print(f"  falling {p['sweep']:8s} {p['label']:28s} error {p['terminal']:+.2e} "
              f"{p['seconds']:.1f} s", flush=True)
    return points


def recommend(points: list[dict], errors) -> list[dict]:
    rows = []
    for error in errors:
        for target in TARGETS:
            best = pareto.cheapest(points, error, target)
            rows.append(dict(error=error, target=target, label=best and best["label"],
                             settings=best and best["settings"],
                             seconds=best and best["seconds"],
                             achieved=best and best[error]))
    return rows


def markdown(rows: list[dict]) -> str:
    lines = ["| accuracy target | cheapest setting that meets it | error | seconds |",
             "|---|---|---|---|"]
    for r in rows:
        what = f"{r['error']} within {100 * r['target']:g} %"
        lines.append(f"| {what} | missed by every setting tried | | |" if r["label"] is None
                     else f"| {what} | {r['label']} | {100 * r['achieved']:+.3g} % | "
                          f"{r['seconds']:.3g} |")
    return "\n".join(lines)


def points_markdown(points: list[dict], errors) -> str:
    pct = lambda v: "-" if v is None else f"{100 * v:+.3g} %"  # noqa: E731
    lines = ["| setting | N | seconds | " + " | ".join(errors) + " |",
             "|---" * (3 + len(errors)) + "|"]
    lines += [f"| {p['label']} | {p.get('n', '')} | {p['seconds']:.1f} | "
              + " | ".join(pct(p[e]) for e in errors) + " |" for p in points]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default="bed,falling,contact,growth",
                    help="comma-separated subset of bed, falling, contact, growth; the others are "
                         "kept from the existing JSON ('' only redraws the plots and tables)")
    ap.add_argument("--only", default="", help="bed: rerun only the sweeps of these "
                    "comma-separated labels (e.g. '9 cells across'), keep the others' points")
    ap.add_argument("--quick", action="store_true", help="tiny cases, for a smoke test")
    args = ap.parse_args()
    parts = set(args.parts.split(","))
    path = HERE / "results" / ("time_vs_error_quick.json" if args.quick else "time_vs_error.json")
    res = json.loads(path.read_text()) if path.exists() else {}
    if "bed" in parts:
        only = set(args.only.split(",")) if args.only else None
        kept = [p for p in res.get("bed", {}).get("points", [])
                if only is not None and config_of(p) not in only]
        res["bed"] = dict(scene=BASE, d_f=D_F, points=kept + run_bed(args.quick, only))
    if "falling" in parts:
        res["falling"] = dict(points=run_falling(args.quick))
    if "contact" in parts:
        from benchmarks.contact_rebound import run_contact

        res["contact"] = dict(points=run_contact(args.quick))
    if "growth" in parts:
        from benchmarks import cost_growth

        sizes = (1_000, 3_000) if args.quick else cost_growth.SIZES
        grids = ((4, 12, 4),) if args.quick else cost_growth.GAS_GRIDS
        res["growth"] = dict(dem=cost_growth.dem_growth(sizes), gas=cost_growth.gas_growth(grids))
    tag = "_quick" if args.quick else ""
    if "bed" in res:
        pts = res["bed"]["points"]
        derived_errors(pts)
        res["bed"]["recommendations"] = recommend(pts, BED_ERRORS)
        res["bed"]["pareto_front"] = {e: [p["label"] for p in pareto.front(pts, e)]
                                      for e in BED_ERRORS}
        for e, title in BED_ERRORS.items():
            pareto.plot(HERE / "results" / f"time_vs_error{tag}_{e}.png", pts, e,
                        f"fluidised bed (d_f = 4 mm, sub-box):\n{title}")
        print(points_markdown(pts, BED_ERRORS))
        print(markdown(res["bed"]["recommendations"]))
    if "falling" in res:
        pts = res["falling"]["points"]
        res["falling"]["recommendations"] = recommend(pts, ("terminal",))
        pareto.plot(HERE / "results" / f"time_vs_error{tag}_falling.png", pts, "terminal",
                    "falling particle:\nvelocity vs Eq. 30 (one-way), terminal shift (two-way)")
        print(points_markdown(pts, ("terminal",)))
        print(markdown(res["falling"]["recommendations"]))
    if "contact" in res:
        pts = res["contact"]["points"]
        res["contact"]["recommendations"] = recommend(pts, ("rebound",))
        pareto.plot(HERE / "results" / f"time_vs_error{tag}_rebound.png", pts, "rebound",
                    "head-on impact, e = 0.5: rebound vs e (worst onset),\n"
                    "seconds: DEM step of the settled 6 mm bed")
        print(points_markdown(pts, ("rebound",)))
        print(markdown(res["contact"]["recommendations"]))
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(res, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
