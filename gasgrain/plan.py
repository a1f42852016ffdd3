"""`gasgrain run SCENE --plan`: the runs of a study and what each will cost, before any
of them runs.

Per (case, inflow) run: its particles, DEM and gas steps, and core-hours projected
from rates measured here and now. For each case, a few coupled steps of its run at
the highest inflow (the dearest gas solves) are timed with the run's own code, after
one step that compiles and factorises; the DEM's share scales with the particles, the
gas's (with the exchange and the loop's own work: "gas+exch.") with the gas steps. A
bed that is not settled yet (no cached bed) is stood in for by a simple cubic lattice
of its particles filling the bed's height: its N is then an estimate at a solids
fraction of 0.60, its DEM rate per particle-step the lattice's. Settling (once per bed, then cached) and output are not in the figures.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mpi4py import MPI

from gasgrain.cases import Case, cases_of, run_duration, run_name
from gasgrain.fluidised_bed import coupled_start, new_simulation, settled_bed, settled_path
from gasgrain.scene_checks import ASSUMED_SOLIDS, estimated_particles
from gasgrain.scene_model import StudyScene

#: Coupled steps timed per case, after the first.
TIMED_STEPS = 3


@dataclass
class CaseRates:
    """Measured costs of one case's coupled step."""

    particles: int
    estimated: bool         # no settled bed yet: N and the DEM rate from a lattice
    dem_dt: float
    gas_dt: float
    dem_s_per_particle_step: float
    gas_s_per_step: float    # with the exchange and the loop's own work


def lattice_bed(scene: StudyScene, case: Case) -> dict:
    """A stand-in for an unsettled bed: spheres of the case's diameter touching on a
    simple cubic lattice up to the fill height (solids 0.52); its packing figures (for
    the gas step's cap) are the assumed settled ones."""
    size = np.asarray(scene.vessel.size, float)
    d = case.diameter
    top = scene.vessel.fill_fraction * size[1]
    axes = [np.arange(0.5 * d, extent - 0.5 * d + 1e-12, d) for extent in (size[0], top, size[2])]
    x = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return {"x": x, "r": np.full(len(x), 0.5 * d), "materials": np.zeros(len(x), np.int32),
            "history": new_simulation(scene, case).contact_history(),  # none, of the law's width
            "packing": dict(n=len(x), bed=ASSUMED_SOLIDS, bulk=ASSUMED_SOLIDS, height=top)}


def measure_case(scene: StudyScene, case: Case, cache: Path) -> CaseRates:
    settled = settled_path(scene, case, cache).exists()
    bed = settled_bed(scene, case, cache) if settled else lattice_bed(scene, case)
    with tempfile.TemporaryDirectory() as folder:
        bed_of_run = coupled_start(scene, case, bed, max(scene.cases.inflow), Path(folder),
                                   MPI.COMM_SELF)
        sim, run = bed_of_run.sim, bed_of_run.coupled
        run.step()  # compiles, factorises: not what a step costs
        t = run.timing
        dem0, ps0 = t.dem_s, t.particle_steps
        t0 = time.perf_counter()
        run.step(TIMED_STEPS)
        wall = time.perf_counter() - t0
        bed_of_run.gas_writer.close()
    dem = t.dem_s - dem0
    n = len(bed["r"])
    if not settled:
        n = estimated_particles(scene, case.diameter)
    return CaseRates(particles=n, estimated=not settled, dem_dt=sim.dt, gas_dt=run.gas_dt,
                     dem_s_per_particle_step=dem / (t.particle_steps - ps0),
                     gas_s_per_step=(wall - dem) / TIMED_STEPS)


def plan_rows(scene: StudyScene, cache: Path) -> list[dict]:
    """One row per run of the scene's study, in the order the study runs them."""
    rows = []
    for case in cases_of(scene):
        rates = measure_case(scene, case, cache)
        for u in scene.cases.inflow:
            duration = run_duration(scene, u)
            gas_steps = int(round(duration / rates.gas_dt))
            dem_steps = int(round(duration / rates.dem_dt))
            dem_s = rates.particles * dem_steps * rates.dem_s_per_particle_step
            gas_s = gas_steps * rates.gas_s_per_step
            rows.append(dict(run=run_name(case, u), particles=rates.particles,
                             estimated=rates.estimated, dem_steps=dem_steps,
                             gas_steps=gas_steps, dem_core_h=dem_s / 3600,
                             gas_core_h=gas_s / 3600, core_h=(dem_s + gas_s) / 3600))
    return rows


def print_plan(rows: list[dict], jobs: int) -> None:
    print(f"{'run':28s} {'particles':>10s} {'DEM steps':>10s} {'gas steps':>9s} "
          f"{'DEM core-h':>10s} {'gas+exch.':>10s} {'core-h':>8s}")
    for r in rows:
        n = f"~{r['particles']}" if r["estimated"] else str(r["particles"])
        print(f"{r['run']:28s} {n:>10s} {r['dem_steps']:10d} {r['gas_steps']:9d} "
              f"{r['dem_core_h']:10.3g} {r['gas_core_h']:10.3g} {r['core_h']:8.3g}")
    total = sum(r["core_h"] for r in rows)
    longest = max(r["core_h"] for r in rows)
    # the runs share `jobs` workers; the study takes at least its longest run
    wall = max(total / jobs, longest)
    print(f"total {total:.3g} core-h: about {wall:.3g} h on {jobs} core(s), one run per "
          f"core (a run decomposed over k ranks costs its core-h / its parallel efficiency)")
    if any(r["estimated"] for r in rows):
        print("~: no settled bed yet, N estimated at solids fraction "
              f"{ASSUMED_SOLIDS:.2f}; settling (once per bed) is not in the figures")
