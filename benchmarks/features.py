"""What each optional piece costs: every feature off and on, measured in one process,
the variants interleaved `--repeats` times and the fastest of each kept.

Scene: the demo's settled 6 mm bed (gasgrain.fluidised_bed.settled_bed on
demos/scenes/fluidised_bed.toml: 11k particles, the paper's box, Table 1's contacts,
dt = t_c/20, its contact history).
DEM pieces (`--dem-steps` steps after an untimed first step, from the settled state):
  bare core      the compiled core stepped directly (dem_core's DemSystem.step, no
                 Python checks), stability monitor off;
  DEM-only scene the scene's own Simulation (gasgrain.fluidised_bed.new_simulation)
                 advanced by Simulation.run, as settling and DEM-only demos do
                 (overlap monitor, NaN check, energy monitor every 1,000 steps;
                 also with the overlap monitor off, to separate the two);
  each feature against the default Simulation (monitor on, planes, mu = 0.1, no gas):
  stability monitor off; friction off (mu = 0: tangential history, torques and
  rotation all go together); rotation alone off (Simulation(rotation=False): the
  particles slide with friction and history but do not spin); mesh walls (the box as 12
  triangles) instead of six planes; gas forces on with held fields (a 0.2 m/s
  upflow that leaves the bed packed, so the contacts stay the same): drag only
  (grad p = 0), with a pressure gradient of 1 Pa/m, that with the pressure-gradient
  force switched off (enable_gas(pressure_gradient=False)), and the force itself
  held between couplings (enable_gas(hold_forces=True), refreshed every
  coupling interval of the demo, n_c DEM steps).
Coupled pieces (inflow 1.2 m/s, paper grid 10 x 30 x 10, gas_dt 2 ms):
  gas solve      one CoupledSimulation advanced `--gas-steps` coupled steps, against
                 the same simulation's DEM with its gas forces held for as many DEM
                 steps, and a DEM-only twin without gas forces;
  output         gasgrain.fluidised_bed.run_inflow for `--output-time` s with no
                 checkpoint and no ParaView files (output.snapshot = false), with
                 checkpoints (every output_time/2), and with those plus
                 the ParaView files and figures; the samples (probes.csv) and
                 summary.json are always written.
Writes benchmarks/results/features.json.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import shutil
import time
from pathlib import Path

import numpy as np

from dem_core import Simulation
from dem_core.surfaces import TriangleSurface

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SCENE_FILE = ROOT / "demos" / "scenes" / "fluidised_bed.toml"
CACHE = ROOT / "results" / "checkpoints"  # the demo's own settled beds
WORK = HERE / "work" / "features"
INFLOW = 1.2
HELD_INFLOW = 0.2  # m/s, superficial, of the held gas fields (lift-off: 1.26 m/s)


def demo_scene(**cases):
    from gasgrain.scene import load

    scene = load(SCENE_FILE)
    scene.cases = dataclasses.replace(scene.cases, resolved=[0.006], coarse_grain=[], **cases)
    return scene


def box_triangles(hi) -> TriangleSurface:
    """The box [0, hi] as 12 triangles (two per face)."""
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float) * hi
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return TriangleSurface(corners, [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])


def dem_variants(scene, bed: dict) -> dict:
    """name -> () -> (simulation, advance(n)); every one starts from the settled bed."""
    from coupling.policy import coupling_interval_for
    from dem_core import ContactLaw
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import contact_law, new_simulation

    case = Case(0.006, 0.006)
    size = np.asarray(scene.vessel.size, float)

    def make(law=None, monitor=True, walls="planes", gas=None, rotation=True, **gas_options):
        if walls == "scene":
            quiet = copy.deepcopy(scene)
            quiet.contact.overlap_limit = scene.contact.overlap_limit if monitor else 0.0
            sim = new_simulation(quiet, case)
        else:
            sim = Simulation(law or contact_law(scene, case), rotation=rotation,
                             overlap_limit=scene.contact.overlap_limit if monitor else 0.0)
            if walls == "planes":
                sim.add_box(np.zeros(3), size)
            else:
                sim.add_surface(box_triangles(size))
        sim.add_particles(bed["x"], bed["r"], scene.particles.density)
        if law is None or law.friction > 0:  # (the scene's law has friction)
            sim.set_contact_history(bed["history"])
        sim.dt = sim.contact_time() / scene.contact.dt_fraction
        if gas is not None:
            sim.enable_gas(scene.gas.drag, scene.gas.density,
                           scene.gas.viscosity, **gas_options)
            # a slow upflow keeps the bed packed, so the contacts (and their cost) stay
            # those of the gas-free runs: only the gas-force evaluation is added
            void = 1.0 - bed["packing"]["bulk"]
            sim.gas_fraction[:] = void
            sim.gas_velocity[:] = (0.0, HELD_INFLOW / void, 0.0)
            sim.pressure_gradient[:] = gas
        sim.step(0)
        return sim

    def stepper(**kw):
        def build():
            sim = make(**kw)
            return sim, sim.step
        return build

    def held_forces():
        def build():
            sim = make(gas=(0.0, -1.0, 0.0), hold_forces=True)
            every = coupling_interval_for(sim.dt, scene.gas.gas_dt)

            def advance(n):  # refreshed as the coupling does, once per interval
                for _ in range(n // every):
                    sim.step(every)
                    sim.refresh_gas_forces()
                sim.step(n % every)
            return sim, advance
        return build

    def bare():
        sim = make(monitor=False)
        return sim, sim._core.step  # the compiled core itself: no wrapper checks

    def scene_run(monitor=True):
        def build():
            sim = make(walls="scene", monitor=monitor)
            return sim, lambda n: sim.run(n * sim.dt)
        return build

    mu0 = ContactLaw(stiffness=scene.contact.stiffness,
                     restitution=scene.contact.restitution, friction=0.0)
    return {"bare core": bare, "DEM-only scene": scene_run(),
            "DEM-only scene, monitor off": scene_run(monitor=False),
            "default Simulation": stepper(),
            "monitor off": stepper(monitor=False), "friction off (mu = 0)": stepper(law=mu0),
            "rotation off": stepper(rotation=False),
            "mesh walls (12 triangles)": stepper(walls="mesh"),
            "gas forces, held (drag)": stepper(gas=(0.0, 0.0, 0.0)),
            "gas forces, held (drag + grad p)": stepper(gas=(0.0, -1.0, 0.0)),
            "gas forces, held (drag + grad p), pressure-gradient force off":
                stepper(gas=(0.0, -1.0, 0.0), pressure_gradient=False),
            "gas forces held over the coupling interval": held_forces()}


def time_dem(variants: dict, steps: int, repeats: int) -> dict:
    walls = {name: [] for name in variants}
    for _ in range(repeats):
        for name, build in variants.items():
            sim, advance = build()
            t0 = time.perf_counter()
            advance(steps)
            walls[name].append(time.perf_counter() - t0)
            del sim
    return {name: dict(best_s=min(w), runs_s=w) for name, w in walls.items()}


def time_gas_solve(scene, bed: dict, steps: int, repeats: int) -> dict:
    """Coupled steps against the same DEM with held gas forces and a gas-free twin,
    interleaved on one evolving state (a packed bed near lift-off changes little)."""
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import coupled_start, new_simulation

    case = Case(0.006, 0.006)
    run = coupled_start(scene, case, bed, INFLOW, WORK / "gas_solve").coupled
    sim = run.sim
    twin = new_simulation(scene, case)  # the same DEM without gas
    twin.add_particles(bed["x"], bed["r"], scene.particles.density)
    twin.set_contact_history(bed["history"])
    twin.dt = sim.dt
    run.step(1)  # first factorisation and form set-up
    twin.step(0)
    n = steps * run.coupling_interval
    walls = {"gas solve on (coupled steps)": [], "gas solve off (DEM, gas forces held)": [],
             "no gas (DEM only)": []}
    for _ in range(repeats):
        for name, advance in zip(walls, (lambda: run.step(steps), lambda: sim.step(n),
                                         lambda: twin.step(n))):
            t0 = time.perf_counter()
            advance()
            walls[name].append(time.perf_counter() - t0)
    return dict(coupled_steps=steps, dem_steps=n, coupling_interval=run.coupling_interval,
                **{name: dict(best_s=min(w), runs_s=w) for name, w in walls.items()})


def time_output(scene, bed: dict, duration: float, repeats: int) -> dict:
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import run_inflow

    case = Case(0.006, 0.006)
    walls = {"output off": [], "checkpoints": [], "output on": []}
    for _ in range(repeats):
        for name in walls:
            s = copy.deepcopy(scene)
            s.cases = dataclasses.replace(s.cases, duration=duration, sample_after=0.0)
            s.output = dataclasses.replace(  # (off: no checkpoint falls within the run)
                s.output, snapshot=name == "output on",
                checkpoint_every=10 * duration if name == "output off" else duration / 2)
            out = WORK / "output"
            shutil.rmtree(out, ignore_errors=True)
            t0 = time.perf_counter()
            run_inflow(s, case, bed, INFLOW, out)
            walls[name].append(time.perf_counter() - t0)
    return dict(duration=duration,
                **{name: dict(best_s=min(w), runs_s=w) for name, w in walls.items()})


def table(res: dict) -> list[dict]:
    """Rows: feature, off and on (fastest runs) [s], on/off - 1 of those, and the
    median of the ratios of the runs of one repeat (taken back to back: robust where
    the machine's load drifts between repeats)."""
    d, g, o = res["dem"], res["gas_solve"], res["output"]

    def row(feature, off, on, note=""):
        paired = float(np.median([b / a for a, b in zip(off["runs_s"], on["runs_s"])]))
        return dict(feature=feature, off_s=off["best_s"], on_s=on["best_s"],
                    on_over_off_minus_1=on["best_s"] / off["best_s"] - 1.0,
                    paired_median_minus_1=paired - 1.0, note=note)

    ref = d["default Simulation"]
    held = d["gas forces, held (drag)"]
    return [
        row("DEM-only scene vs bare core", d["bare core"], d["DEM-only scene"],
            "target: within 5 %"),
        row("energy monitor and run loop (Simulation.run)", d["bare core"],
            d["DEM-only scene, monitor off"], "no switch"),
        row("every piece off: Simulation.step vs bare core", d["bare core"], d["monitor off"],
            "the Python wrapper's checks"),
        row("stability monitor", d["monitor off"], ref, "compiled out when off"),
        row("friction, tangential history, rotation", d["friction off (mu = 0)"], ref,
            "mu = 0 switches all three"),
        row("rotation (with friction)", d["rotation off"], ref, "Simulation(rotation=False)"),
        row("friction and tangential history, not rotating", d["friction off (mu = 0)"],
            d["rotation off"], "mu > 0, rotation off"),
        row("mesh walls instead of planes", ref, d["mesh walls (12 triangles)"]),
        row("gas forces in the DEM step (held fields)", ref, held),
        row("pressure-gradient force", held, d["gas forces, held (drag + grad p)"],
            "grad p = 0 vs set"),
        row("pressure-gradient force switched off", held,
            d["gas forces, held (drag + grad p), pressure-gradient force off"],
            "off vs grad p = 0: target under 2 %"),
        row("gas forces held over the coupling interval", ref,
            d["gas forces held over the coupling interval"],
            "vs no gas forces; re-evaluated each step: the row above"),
        row("gas solve", g["gas solve off (DEM, gas forces held)"],
            g["gas solve on (coupled steps)"]),
        row("gas forces at all (DEM only vs held gas forces)", g["no gas (DEM only)"],
            g["gas solve off (DEM, gas forces held)"]),
        row("output: checkpoints", o["output off"], o["checkpoints"],
            f"{o['duration']:g} s run, one every {o['duration'] / 2:g} s"),
        row("output: ParaView files and figures", o["checkpoints"], o["output on"],
            "particles at the start and end, gas (VTX) at the end, two PNGs"),
    ]


def markdown(rows: list[dict]) -> str:
    lines = ["| piece | off [s] | on [s] | on/off - 1 | paired median | note |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['feature']} | {r['off_s']:.3f} | {r['on_s']:.3f} | "
              f"{100 * r['on_over_off_minus_1']:+.1f} % | "
              f"{100 * r['paired_median_minus_1']:+.1f} % | {r['note']} |" for r in rows]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dem-steps", type=int, default=2000)
    ap.add_argument("--gas-steps", type=int, default=10)
    ap.add_argument("--output-time", type=float, default=0.05, help="simulated s per output run")
    # many short interleaved repeats: the fastest of each filters bursts of other load
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--output-repeats", type=int, default=3)
    ap.add_argument("--table", action="store_true", help="print the table of the existing JSON")
    args = ap.parse_args()
    out = HERE / "results" / "features.json"
    if args.table:  # recomputed from the stored timings
        res = json.loads(out.read_text())
        res["table"] = table(res)
        out.write_text(json.dumps(res, indent=1))
        print(markdown(res["table"]))
        return
    import dolfinx_solver  # noqa: F401  (before dolfinx)

    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import settled_bed

    scene = demo_scene()
    bed = settled_bed(scene, Case(0.006, 0.006), CACHE)
    t0 = time.perf_counter()
    res = dict(particles=len(bed["x"]), repeats=args.repeats, dem_steps=args.dem_steps)
    res["dem"] = time_dem(dem_variants(scene, bed), args.dem_steps, args.repeats)
    res["gas_solve"] = time_gas_solve(scene, bed, args.gas_steps, args.repeats)
    res["output"] = time_output(scene, bed, args.output_time, args.output_repeats)
    res["table"] = table(res)
    res["wall_s"] = time.perf_counter() - t0
    print(markdown(res["table"]))
    out.write_text(json.dumps(res, indent=1))
    print(f"wrote {out} ({res['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
