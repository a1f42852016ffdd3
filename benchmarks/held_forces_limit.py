"""Where held gas forces stop being safe: the s = 60 stress bed, held and re-evaluated.

Scene: tests/coupling/test_stress.py's coarse grain of d_f = 50 um in 3 mm particles
(s = 60) in a 0.03 x 0.09 x 0.03 m box of 3 x 9 x 3 cells, fluidised at 3x its
Ergun/Eq. 34 lift-off velocity for 0.2 s, sampled over the last 0.1 s. Its drag
response time at lift-off is tau_p = 0.75 ms, so the scenes cap gas_dt at tau_p/2.
Three runs: the forces held at that capped step (what holding unconditionally would do),
held at the "auto" bound gas_dt = 0.02 tau_p (coupling.policy.HOLD_TAU_FRACTION), and
re-evaluated at every DEM step at tau_p/2 (what "auto" picks here). Recorded: whether
the run finished, the plateau against the bed weight per height, the shortest
response time the loop saw (CouplingWarning) and the coupled loop's seconds.
Writes benchmarks/results/held_forces_limit.json.
"""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SCENE_FILE = HERE.parent / "demos" / "scenes" / "fluidised_bed.toml"
BED = ["vessel.size=[0.03,0.09,0.03]", "vessel.cells=[3,9,3]", "cases.resolved=[]",
       "cases.coarse_grain=[[5e-5,0.003]]", "cases.duration=0.2", "cases.sample_after=0.1",
       "output.snapshot=false"]
CACHE = HERE.parent / "results" / "checkpoints"


def run(label: str, overrides: list[str], inflow: float) -> dict:
    from coupling import CouplingWarning
    from dem_core import InstabilityError
    from gasgrain.cases import cases_of
    from gasgrain.fluidised_bed import gas_step_and_hold, run_inflow, settled_bed
    from gasgrain.scene import load

    scene = load(SCENE_FILE, BED + overrides)
    (case,) = cases_of(scene)
    bed = settled_bed(scene, case, CACHE)
    weight = bed["packing"]["n"] * 1000.0 * np.pi / 6 * case.diameter ** 3 * 9.81
    per_height = weight / (0.03 * 0.03 * bed["packing"]["height"])
    gas_dt, held = gas_step_and_hold(scene, case, bed)
    row = dict(label=label, gas_dt=gas_dt, held=held)
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", CouplingWarning)
        try:
            r = run_inflow(scene, case, bed, inflow, None)
            row.update(finished=True, plateau_error=r.mean / per_height - 1.0,
                       loop_s=r.timing["dem_s"] + r.timing["exchange_s"] + r.timing["gas_s"])
        except InstabilityError as e:
            row.update(finished=False, stopped=str(e).split(":")[0])
    row["wall_s"] = time.perf_counter() - t0
    row["coupling_warnings"] = [str(w.message) for w in caught
                                if issubclass(w.category, CouplingWarning)][:1]
    print(f"{label}: gas_dt {1e3 * row['gas_dt']:.4g} ms, held {row['held']}, "
          + (f"plateau {100 * row['plateau_error']:+.1f} % of the weight, loop "
             f"{row['loop_s']:.0f} s" if row["finished"] else f"stopped ({row['stopped']})")
          + (", CouplingWarning" if row["coupling_warnings"] else ""), flush=True)
    return row


def main() -> None:
    import dolfinx_solver  # noqa: F401  (before dolfinx)

    from gasgrain.correlations import ergun_liftoff_velocity
    from gasgrain.cases import cases_of
    from gasgrain.bed.gas import response_times
    from gasgrain.fluidised_bed import particle_kinds, settled_bed
    from gasgrain.scene import load

    scene = load(SCENE_FILE, BED)
    (case,) = cases_of(scene)
    bed = settled_bed(scene, case, CACHE)
    (tau,) = response_times(scene.gas, particle_kinds(scene, case, bed),
                            1.0 - bed["packing"]["bulk"])
    inflow = 3.0 * ergun_liftoff_velocity(0.42, case.fine_diameter, 1000.0, 1.2, 1.8e-5)
    rows = [run("held at tau_p/2", ["gas.hold_forces=true"], inflow),
            run("held at 0.02 tau_p", ["gas.hold_forces=true",
                                       f"gas.gas_dt={float(0.02 * tau)!r}"], inflow),
            run("auto (re-evaluated at tau_p/2)", [], inflow)]
    out = HERE / "results" / "held_forces_limit.json"
    out.write_text(json.dumps(dict(tau_p=tau, inflow=inflow, rows=rows), indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
