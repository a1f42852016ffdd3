"""Table 3's T/T^CGM: what a coarse grain saves on the paper's bed, per simulated second.

For each fine diameter d_f (4, 3, 2 mm) the resolved bed of d_f and its coarse grain
(d_c = 6 mm, s = 1.5, 2, 3) run coupled, one after the other in this one process, at
0.4 m/s (packed for every d_f here: Eq. 34's lift-off of 2 mm is 0.57 m/s) for the
same simulated time from their settled beds. T is the coupled loop's time per
simulated second (DEM, exchange and gas; the set-up of mesh, forms and bed is left
out, a full run pays it once); its CPU time is recorded beside the wall time, as the
ratio of CPU times does not move when the other core is busy. The scene file's
settings (gas forces "auto": held over each gas step in all of these beds); --set
gas.hold_forces=false gives the runs with the drag re-evaluated at every DEM step
(rows keep both).

Beds: the demo's settled beds (gasgrain.fluidised_bed.settled_bed, kept in
results/checkpoints; a fresh machine settles them: 4 mm ~7 min, 3 mm ~26 min). The
resolved 2 mm bed would take ~2.7 core-hours to rain-fill and settle (the 4 mm
bed's 422 s x 8 times the particles x 2.8 times the steps), so it is built instead
from the settled 4 mm bed at half scale, tiled 2 x 2 x 2 in the same box: the same
packing (the seams between tiles aside) and the same contacts per particle, which
is what the time per step depends on (compare dem_ns_per_particle_step with the
4 mm bed's); its springs start empty. It is a bed for timing, not for the pressure
drop.
Writes benchmarks/results/coarse_grain_speedup.json.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SCENE_FILE = ROOT / "demos" / "scenes" / "fluidised_bed.toml"
CACHE = ROOT / "results" / "checkpoints"
INFLOW = 0.4
COARSE = 0.006


def scene_for(duration: float, overrides=()):
    from gasgrain.scene import load

    scene = load(SCENE_FILE, list(overrides))
    scene.cases = dataclasses.replace(scene.cases, inflow=[INFLOW], duration=duration,
                                      sample_after=duration / 2)
    scene.output.snapshot = False
    return scene


def tiled_bed(bed: dict, size) -> dict:
    """`bed` at half scale, 2 x 2 x 2 times in the box of `size`: each upper tile sits
    on the highest particle top of the one below, so no two tiles overlap."""
    from dem_core.contact_history import ContactHistory
    from dem_core.packing import measure_packing

    x, r = 0.5 * bed["x"], 0.5 * bed["r"]
    lift = float(np.max(x[:, 1] + r))
    shifts = [np.array([i * size[0] / 2, j * lift, k * size[2] / 2])
              for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    x = np.concatenate([x + s for s in shifts])
    r = np.tile(r, len(shifts))
    pk = measure_packing(x, r, np.zeros(3), size)
    three = np.zeros((0, 3))
    empty = ContactHistory(np.zeros((0, 2), np.int64), three, np.zeros(0, np.int64),
                           np.zeros(0, np.int64), three, three)
    return {"x": x, "r": r, "materials": np.tile(bed["materials"], len(shifts)), "history": empty,
            "packing": dict(n=pk.n, bed=pk.bed, bulk=pk.bulk, height=pk.height)}


def time_run(scene, case, bed: dict) -> dict:
    from gasgrain.fluidised_bed import run_inflow

    res = run_inflow(scene, case, bed, INFLOW, None)
    t = res.timing
    loop = t["dem_s"] + t["exchange_s"] + t["gas_s"]
    simulated = scene.cases.duration
    return dict(case=case.name, n=len(bed["x"]), bulk=bed["packing"]["bulk"],
                seconds_per_simulated_s=loop / simulated, cpu_s=t["cpu_s"], loop_s=loop,
                wall_s=res.wall_s, dem_s=t["dem_s"], gas_s=t["gas_s"],
                exchange_s=t["exchange_s"], particle_steps=t["particle_steps"],
                dem_ns_per_particle_step=1e9 * t["dem_s"] / t["particle_steps"],
                gas_steps=t["gas_steps"], hold_forces=t["hold_forces"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=0.02, help="simulated s per run")
    ap.add_argument("--fine", default="0.004,0.003,0.002",
                    help="fine diameters [m] (the JSON keeps the rows of others)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="scene override, e.g. gas.hold_forces=false")
    args = ap.parse_args()
    import dolfinx_solver  # noqa: F401  (before dolfinx)

    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import settled_bed
    from gasgrain.paper import TABLE3

    scene = scene_for(args.time, args.set)
    size = np.asarray(scene.vessel.size, float)
    coarse_bed = settled_bed(scene, Case(COARSE, COARSE), CACHE)
    rows = []
    for d_f in (float(v) for v in args.fine.split(",")):
        fine = Case(d_f, d_f)
        if d_f == 0.002:
            bed = tiled_bed(settled_bed(scene, Case(0.004, 0.004), CACHE), size)
        else:
            bed = settled_bed(scene, fine, CACHE)
        resolved = time_run(scene, fine, bed)
        coarse = time_run(scene, Case(COARSE, d_f), coarse_bed)
        row = dict(d_f=d_f, s=COARSE / d_f, simulated_s=args.time,
                   hold_forces=resolved["hold_forces"] if resolved["hold_forces"] ==
                   coarse["hold_forces"] else "mixed", resolved=resolved, coarse=coarse,
                   tiled_bed=d_f == 0.002, paper=TABLE3[d_f][1],
                   T_over_T_cgm=resolved["loop_s"] / coarse["loop_s"],
                   T_over_T_cgm_cpu=resolved["cpu_s"] / coarse["cpu_s"],
                   particle_steps_ratio=resolved["particle_steps"] / coarse["particle_steps"])
        rows.append(row)
        print(f"d_f = {1e3 * d_f:g} mm (s = {row['s']:g}): N {resolved['n']} / {coarse['n']}, "
              f"{resolved['seconds_per_simulated_s']:.0f} / "
              f"{coarse['seconds_per_simulated_s']:.0f} s per simulated s, "
              f"T/T^CGM {row['T_over_T_cgm']:.2f} (CPU {row['T_over_T_cgm_cpu']:.2f}, "
              f"paper {row['paper']})", flush=True)
    out = HERE / "results" / "coarse_grain_speedup.json"
    # rows of other fine diameters or settings (an earlier --fine, --set) are kept
    key = lambda r: (r["d_f"], r["hold_forces"])  # noqa: E731
    done = {key(r) for r in rows}
    kept = [r for r in json.loads(out.read_text())["rows"] if key(r) not in done] \
        if out.exists() else []
    rows = sorted(kept + rows, key=lambda r: (-r["d_f"], not r["hold_forces"]))
    out.write_text(json.dumps(dict(inflow=INFLOW, rows=rows), indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
