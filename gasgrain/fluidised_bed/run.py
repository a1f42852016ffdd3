"""One inflow of the fluidised-bed study, run as a bed scene (gasgrain.bed): the box
with the case's particles, from the case's settled bed (with its contact springs), the
gas entering through the base at the inflow; what the run samples is read back as a
RunResult. The box's walls are the DEM's planes, the gas leaves at p = 0 through the
top, and the study's measures are the bed scene's probes:

- G: the drop between the inlet and the outlet (their area means of p), less the gas
  column's weight, per settled height H (Table 2's bed surface height);
- the in-bed slope: -dp/dy fitted over the pressure nodes between 15 % and 85 % of H,
  less rho_g g;
- the walls' share: their vertical load, averaged over the gas steps of each sample
  interval, over the weight of the particles present;
- the expansion (mean height over the settled bed's), the centre of mass's rise
  velocity, the particles' kinetic energy and how many have left (an open top).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from mpi4py import MPI

from gasgrain.bed.fluidisation import BAND_FRACTIONS
from gasgrain.cases import Case, run_duration, run_name
from gasgrain.correlations import G
from gasgrain.fluidised_bed.results import RunResult
from gasgrain.fluidised_bed.settling import save_settled
from gasgrain.scene_model import StudyScene

#: The study's samples: the bed scene's probes behind them.
PROBES = [{"name": "drop", "kind": "pressure_drop", "between": ["inlet", "outlet"]},
          {"name": "mean_height", "kind": "mean_height"},
          {"name": "walls", "kind": "wall_load"}, {"name": "mass", "kind": "mass"},
          {"name": "particles", "kind": "particles"},
          {"name": "kinetic_energy", "kind": "kinetic_energy"},
          {"name": "rise_velocity", "kind": "rise_velocity"}]


def bed_scene(scene: StudyScene, case: Case, inflow: float, bed_file: Path, height: float):
    """The bed scene of one run: the case's particles (one species per material) in the
    box, filled from `bed_file` (settled, H = `height`), the gas at `inflow`."""
    from gasgrain.bed.scene import read_bed_scene
    from gasgrain.scene_model import Contact

    v, g, o = scene.vessel, scene.gas, scene.output
    scale = case.scale ** 3 if scene.contact.scale_contacts else 1.0  # (Eq. 16, 20)
    materials = []
    for m in scene.materials:
        table = {k: val for k, val in m.as_dict().items() if val is not None}
        for k in ("stiffness", "tangential_stiffness"):
            if k in table:
                table[k] *= scale
        materials.append(table)
    vessel = ({"mesh": str(Path(v.mesh).resolve())} if v.mesh else
              {"generator": "box", "parameters": {"size": list(v.size), "cells": list(v.cells)}})
    raw = {
        "scene": {"kind": "bed", "name": run_name(case, inflow)},
        "vessel": {**vessel, "gravity": [0.0, -G, 0.0], "wall_material": v.wall_material},
        "boundaries": [{"group": "inlet", "gas": "inlet", "velocity": inflow},
                       {"group": "outlet", "gas": "outlet",
                        "particles": "open" if v.top == "open" else "wall"},
                       {"group": "walls", "gas": g.walls}],
        "species": [{"name": m.name, "diameter": case.diameter, "coarse_grain": case.scale,
                     "material": m.name} for m in scene.materials],
        "fill": {"method": "file", "file": str(bed_file.resolve())},
        "settle": {"max_time": 0.0},  # (settled already)
        "contact": {k: getattr(scene.contact, k) for k in Contact.__dataclass_fields__
                    if k not in ("stiffness", "restitution", "friction")},
        "materials": materials,
        "gas": {k: getattr(g, k) for k in ("density", "viscosity", "drag", "gas_dt",
                                           "hold_forces", "discretisation", "solver",
                                           "petsc_options", "refactor_every",
                                           "pressure_gradient_force", "filter_length",
                                           "filter_diameters")},
        "run": {"duration": run_duration(scene, inflow)},
        "output": {"sample_every": o.sample_every, "sample_start": scene.cases.sample_after,
                   "checkpoint_every": o.checkpoint_every, "paraview": o.snapshot},
        "probes": PROBES + [{"name": "band", "kind": "pressure_gradient",
                             "heights": [f * height for f in BAND_FRACTIONS]}]}
    return read_bed_scene(raw, bed_file.parent)


def particle_kinds(scene: StudyScene, case: Case, bed: dict) -> list[tuple[float, float, float]]:
    """(diameter, fine diameter, density) of each material of the bed."""
    densities = {scene.materials[m].density for m in np.unique(bed["materials"])}
    return [(case.diameter, case.fine_diameter, rho) for rho in sorted(densities)]


def gas_step_and_hold(scene: StudyScene, case: Case, bed: dict) -> tuple[float, bool]:
    """The gas step (before it is rounded to whole DEM steps) and whether the gas forces
    are held over it, as the run of `case` from `bed` takes them
    (gasgrain.bed.gas.step_and_hold at the bed's void fraction)."""
    from gasgrain.bed.gas import step_and_hold

    return step_and_hold(scene.gas, particle_kinds(scene, case, bed),
                         1.0 - bed["packing"]["bulk"])


def coupled_start(scene: StudyScene, case: Case, bed: dict, inflow: float, folder: Path,
                  comm: MPI.Comm = MPI.COMM_WORLD):
    """The BedRun of one run (in `folder`) at the start of its run phase, the gas on:
    for timing a few of its steps (run.coupled.step; gasgrain.plan, benchmarks)."""
    run = bed_run(scene, case, bed, inflow, folder, comm)
    run.start_coupled()
    return run


def bed_run(scene: StudyScene, case: Case, bed: dict, inflow: float, folder: Path,
            comm: MPI.Comm = MPI.COMM_WORLD, report=None):
    """The gasgrain.bed.run.BedRun of one run in `folder`, the settled bed written there
    (settled.npz) for it to start from (collective)."""
    from gasgrain.bed.run import BedRun

    if comm.rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
        save_settled(folder / "settled.npz", bed)
    comm.Barrier()
    scene_of_run = bed_scene(scene, case, inflow, folder / "settled.npz",
                             bed["packing"]["height"])
    return BedRun(scene_of_run, folder, comm, say=lambda *a, **k: None, report=report,
                  bed_void=1.0 - bed["packing"]["bulk"])  # (Table 2's bulk fraction)


def run_inflow(scene: StudyScene, case: Case, bed: dict, inflow: float, out: Path | None,
               report=None, comm: MPI.Comm = MPI.COMM_WORLD) -> RunResult:
    """Couple the settled bed with gas entering at `inflow` (superficial, m/s), serial
    or decomposed over the ranks of comm (every rank calls it with the same arguments;
    its rank 0 writes the files). report(simulated_seconds, particle_steps) is called
    after each gas step. The run's folder is out/<run> (out None: a temporary one): its
    probes.csv and summary.json, its ParaView files, sections.png and probes.png (with
    output.snapshot), and every output.checkpoint_every a checkpoint, which a later call
    resumes: a serial run is then the same, bit for bit, as the run it was taken
    from."""
    name = run_name(case, inflow)
    temporary = tempfile.TemporaryDirectory() if out is None and comm.rank == 0 else None
    folder = Path(comm.bcast(temporary.name if temporary else None) if out is None
                  else out) / name
    try:
        run = bed_run(scene, case, bed, inflow, folder, comm, report)
        summary = run.run()
        rows = np.array(run.series.rows)
        return _result(scene, name, inflow, bed["packing"]["height"],
                       {k: rows[:, j] for j, k in enumerate(run.series.names)}, summary,
                       0.5 * run.sim.dt)
    finally:
        if temporary is not None:
            temporary.cleanup()


def _result(scene: StudyScene, name: str, inflow: float, height: float, s: dict,
            summary: dict, half: float) -> RunResult:
    """The RunResult of the samples s on the study's schedule: from cases.sample_after,
    every output.sample_every (the settled bed's row and the run's last, where off
    that schedule, left out)."""
    every, due, keep = scene.output.sample_every, scene.cases.sample_after, []
    for k, t in enumerate(s["time"]):
        if k and t >= due - half:
            keep.append(k)
            due += every
    rho_g_g = scene.gas.density * G
    at = {key: values[keep] for key, values in s.items()}
    weight = at["mass"] * G
    with np.errstate(invalid="ignore", divide="ignore"):
        walls = np.where(at["particles"] > 0, at["walls"] / weight, np.nan)
    timing = dict(summary["timing"], cpu_s=summary["cpu_s"], ranks=summary["ranks"])
    return RunResult(
        name, inflow, at["time"].tolist(),
        ((at["drop"] - rho_g_g * scene.vessel.size[1]) / height).tolist(),
        (at["band"] - rho_g_g).tolist(), (at["mean_height"] / s["mean_height"][0] - 1).tolist(),
        walls.tolist(), (summary["inserted"] - at["particles"]).astype(int).tolist(),
        at["kinetic_energy"].tolist(), summary["wall_s"], timing, summary["inserted"],
        at["rise_velocity"].tolist())
