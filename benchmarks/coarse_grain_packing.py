"""The coarse grain's packing in a narrow box: why its lift-off exceeds the resolved bed's.

The settled beds of benchmarks/time_vs_error.py (d_f = 4 mm, the same rain fill, box
and cache: the 0.08 m sub-box at s = 1 to 4, the 0.12 m box at s = 1 to 6) are measured
here, without gas:

* phi_b, the bulk packing N V_p / (A H): Eq. 34's void fraction is 1 - phi_b;
* phi, the interior packing, 2 d from every wall (dem_core.packing.measure_packing);
* each wall's deficit, the thickness of a layer at the interior packing that holds the
  solid the wall region lacks: delta = 2 d (1 - phi_w / phi), phi_w the solid fraction
  of the slab 2 d deep along the wall (exact chords, within the interior range of the
  other two coordinates): the four side walls' mean and the floor's;
* the top's deficit, what is left of the bulk shortfall,
      phi_b = phi (1 - delta_side P / A - (delta_floor + delta_top) / H),
  P / A the cross-section's perimeter over its area (the corners' overlap, second
  order in delta, goes into delta_top).

A wall deficit in proportion to d leaves the coarse bed looser than the fine bed of the
same box by an amount in proportion to (d_c - d_f) / W: Eq. 34 at each bed's own void
then predicts how much later the coarse bed lifts. That prediction is set beside the
lift-off velocities the coupled runs measured (cell_size.py --coarse-grain on two grids
of the sub-box, time_vs_error.py in the 0.12 m box): the part of the coarse grain's
excess the packing explains, and what is left (its error at equal void).
Writes benchmarks/results/coarse_grain_packing.json.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from benchmarks.time_vs_error import CACHE, D_F, LARGE_BOX, scene_for

#: beds narrower than this (in diameters) have an interior (2 d from each wall) under
#: 3 d wide: their interior packing and deficits are left out of the rule's means
MIN_ACROSS = 6.5
HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
BOXES = {"0.08 m sub-box": ({}, (1.0, 1.5, 2.0, 3.0, 4.0)),
         "0.12 m box": (LARGE_BOX, (1.0, 1.5, 2.0, 3.0, 4.0, 6.0))}
#: where the coupled runs' lift-off velocities were measured: (result file, its
#: config label) per box
MEASURED = {"0.08 m sub-box": [("cell_size_coarse_grain.json", "3 cells across"),
                               ("cell_size_coarse_grain.json", "10 cells across, L = 12 mm")],
            "0.12 m box": [("time_vs_error.json", "0.12 m box")]}


def wall_deficits(x: np.ndarray, r: np.ndarray, size: np.ndarray, packing) -> dict:
    """The side walls' mean and the floor's deficit thickness [m], the top's remainder."""
    from dem_core.packing import solid_fraction_in_box

    d, h, phi = 2.0 * float(r.mean()), packing.height, packing.bed
    core_lo = np.array([2 * d, 2 * d, 2 * d])
    core_hi = np.array([size[0] - 2 * d, h - 2 * d, size[2] - 2 * d])

    def deficit(axis: int, at_low: bool) -> float:
        lo, hi = core_lo.copy(), core_hi.copy()
        lo[axis], hi[axis] = (0.0, 2 * d) if at_low else (size[axis] - 2 * d, size[axis])
        return 2 * d * (1.0 - solid_fraction_in_box(x, r, lo, hi) / phi)

    side = float(np.mean([deficit(a, low) for a in (0, 2) for low in (True, False)]))
    floor = deficit(1, True)
    perimeter_over_area = 2.0 * (size[0] + size[2]) / (size[0] * size[2])
    top = h * (1.0 - packing.bulk / phi) - side * perimeter_over_area * h - floor
    return {"side": side, "floor": floor, "top": top}


def measure(box: str, overrides: dict, scales: tuple) -> list[dict]:
    from gasgrain.cases import Case
    from gasgrain.correlations import ergun_liftoff_velocity
    from gasgrain.fluidised_bed import settled_bed
    from dem_core.packing import measure_packing

    rows = []
    for s in scales:
        scene = scene_for((s,), overrides, quick=False)
        size = np.asarray(scene.vessel.size, float)
        bed = settled_bed(scene, Case(round(s * D_F, 6), D_F), CACHE)
        x, r = bed["x"], bed["r"]
        packing = measure_packing(x, r, np.zeros(3), size)
        d = 2.0 * float(r.mean())
        deficits = wall_deficits(x, r, size, packing)
        g, void = scene.gas, 1.0 - packing.bulk
        rows.append({"box": box, "s": s, "d_c": d, "n": len(r), "width": float(size[0]),
                     "height": packing.height, "across": float(size[0] / d),
                     "layers": packing.height / d, "phi_interior": packing.bed,
                     "phi_bulk": packing.bulk, "void": void,
                     **{f"deficit_{k}_over_d": v / d for k, v in deficits.items()},
                     "liftoff_eq34": ergun_liftoff_velocity(void, D_F, scene.particles.density,
                                                            g.density, g.viscosity)})
        print(f"{box}, s = {s:g}: {len(r)} beads, {size[0] / d:.1f} across, "
              f"{packing.height / d:.1f} layers; interior {packing.bed:.3f}, bulk "
              f"{packing.bulk:.3f}; deficits (x d) side {deficits['side'] / d:.3f}, floor "
              f"{deficits['floor'] / d:.3f}, top {deficits['top'] / d:.3f}", flush=True)
    return rows


def measured_liftoff(box: str, s: float) -> dict:
    """The coupled runs' lift-off velocity [m/s] for this box and scale, per grid."""
    out = {}
    for name, config in MEASURED[box]:
        data = json.loads((RESULTS / name).read_text())
        points = data["bed"]["points"] if "bed" in data else data["points"]
        for p in points:
            if p["config"] == config and p["settings"]["s"] == s and p["liftoff"]:
                out[config] = p["liftoff"]
    return out


def compare(rows: list[dict]) -> None:
    """Each bed's Eq. 34 lift-off against the resolved bed's of its box; beside it, on
    each grid where the coupled runs measured one, the lift-off against Eq. 34 at the
    bed's own void and, where the resolved run was measured on that grid too, against
    that run: in all and at equal void (the part the packing does not explain)."""
    for row in rows:
        ref = next(r for r in rows if r["box"] == row["box"] and r["s"] == 1.0)
        row["liftoff_eq34_over_resolved"] = row["liftoff_eq34"] / ref["liftoff_eq34"] - 1.0
        row["measured_liftoff"] = measured_liftoff(row["box"], row["s"])
        row["measured_over_own_eq34"] = {k: v / row["liftoff_eq34"] - 1.0
                                         for k, v in row["measured_liftoff"].items()}
        base = measured_liftoff(row["box"], 1.0)
        row["measured_over_resolved"] = {k: v / base[k] - 1.0
                                         for k, v in row["measured_liftoff"].items() if k in base}
        row["at_equal_void"] = {k: (1.0 + v) / (1.0 + row["liftoff_eq34_over_resolved"]) - 1.0
                                for k, v in row["measured_over_resolved"].items()}


def rule(rows: list[dict]) -> dict:
    """The mean deficits per diameter (beds at least MIN_ACROSS diameters wide), the
    Eq. 34 sensitivity d ln U / d void at the resolved sub-box's void, and the largest
    s (d_f = 4 mm) whose packing alone keeps the lift-off within 5 % of the resolved
    bed's, per box."""
    from gasgrain.correlations import ergun_liftoff_velocity

    scene = scene_for((1.0,), {}, quick=False)
    g, rho_p = scene.gas, scene.particles.density
    fitted = [r for r in rows if r["across"] >= MIN_ACROSS]
    side = float(np.mean([r["deficit_side_over_d"] for r in fitted]))
    vertical = float(np.mean([r["deficit_floor_over_d"] + r["deficit_top_over_d"]
                              for r in fitted]))
    void = next(r["void"] for r in rows if r["s"] == 1.0)
    u = lambda e: ergun_liftoff_velocity(e, D_F, rho_p, g.density, g.viscosity)  # noqa: E731
    sensitivity = (math.log(u(void + 1e-3)) - math.log(u(void - 1e-3))) / 2e-3
    phi = float(np.mean([r["phi_interior"] for r in fitted]))
    limits = {}
    for box in BOXES:
        r0 = next(r for r in rows if r["box"] == box and r["s"] == 1.0)
        per_d = phi * (side * 4.0 / r0["width"] + vertical / r0["height"])  # void per metre of d
        limits[box] = 1.0 + math.log(1.05) / sensitivity / per_d / D_F
    return {"deficit_side_over_d": side, "deficit_floor_plus_top_over_d": vertical,
            "phi_interior": phi, "dlnU_dvoid": sensitivity, "largest_s_within_5pct": limits}


def main() -> None:
    rows = [row for box, (overrides, scales) in BOXES.items()
            for row in measure(box, overrides, scales)]
    compare(rows)
    summary = rule(rows)
    pct = lambda v: f"{100 * v:+.1f} %"  # noqa: E731
    for r in rows:
        if r["s"] != 1.0:
            seen = ", ".join(
                f"{k}: {pct(v)} against its own Eq. 34" + (
                    f", {pct(r['measured_over_resolved'][k])} against s = 1 (at equal void "
                    f"{pct(r['at_equal_void'][k])})" if k in r["at_equal_void"] else "")
                for k, v in r["measured_over_own_eq34"].items()) or "-"
            print(f"{r['box']}, s = {r['s']:g}: void {r['void']:.4f}, Eq. 34 lift-off "
                  f"{pct(r['liftoff_eq34_over_resolved'])} against s = 1; measured {seen}")
    print(f"deficits per diameter: side {summary['deficit_side_over_d']:.3f}, floor + top "
          f"{summary['deficit_floor_plus_top_over_d']:.3f}; d ln U / d void "
          f"{summary['dlnU_dvoid']:.2f}; largest s within 5 % by the packing alone: " +
          ", ".join(f"{b} {v:.2f}" for b, v in summary["largest_s_within_5pct"].items()))
    (RESULTS / "coarse_grain_packing.json").write_text(json.dumps(
        {"doc": __doc__, "beds": rows, "summary": summary}, indent=1))


if __name__ == "__main__":
    main()
