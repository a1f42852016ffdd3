"""The fluidisation study of a bed scene (`[study] analysis = "fluidisation"`): the scene
run once at each inlet velocity (a sweep), and from the runs the classic figures of a
fluidised bed, by the paper's study's analysis (gasgrain.analysis.analyse_runs):

- each run's gradient G: the mean pressure drop from the inlet to the outlet over the
  sampled window, less the gas column's weight, per settled bed height H; and its
  in-bed gradient, -dp/dh fitted over the pressure nodes between 15 % and 85 % of H,
  less the gas's weight; the walls' share of the weight (their load averaged over
  each sample's interval) and the centre of mass's rise velocity;
- each run's regime (gasgrain.analysis.regime): packed (the particles' mean height rose
  by at most 1 %), fluidised (it rose, and the walls carry under 5 % of the bed's
  weight), or held (by a lid, or by the floor and walls);
- the packed branch against Ergun's equation (Eq. 33 of Hilton & Cleary): in the bed
  (`ergun_error_prelift`) and as the drop per height (`ergun_error_prelift_bed_drop`,
  which the top's cell lowers: docs/validation/bed_surface.md), the
  fluidised runs' plateau against the buoyant weight per height (Eq. 34; the plateau
  of every lifted run beside it), and the lift-off velocity where the packed branch's
  scale c times Ergun's curve reaches the plateau, against the Ergun/Eq. 34
  intersection and Wen & Yu's correlation.

The vessel must be a column above a flat inlet: the void fraction is the settled
bed's, 1 - V_s / (A H), with A the inlet's area and H the 98th percentile of the
particles' tops; Ergun's diameter is the Sauter mean of the diameters whose drag the
particles take (d / s for a coarse grain), the density the solids' mean.
"""

from __future__ import annotations

import copy
import csv
import json
from pathlib import Path

import numpy as np

from gasgrain.analysis import analyse_runs
from gasgrain.bed.model import Study
from gasgrain.scene_schema import SceneError
from gasgrain.tables import read_table

#: The probes every run of the study records (their columns in probes.csv).
DROP, BAND, MEAN_HEIGHT, BED_HEIGHT, WALLS, MASS, RISE = (
    "study_drop_Pa", "study_band_gradient_Pa_m", "study_mean_height_m", "study_bed_height_m",
    "study_wall_load_N", "study_mass_kg", "study_rise_velocity_m_s")
#: The in-bed band, in fractions of the settled bed's height: the paper's study's,
#: away from the distributor and from the top, whose cell smears the bed's surface.
BAND_FRACTIONS = [0.15, 0.85]


def _only(raw: dict, role: str, given: str) -> tuple[int, str]:
    """(index, group) of the [[boundaries]] entry with gas role `role` named `given`,
    or the only one."""
    entries = [(k, b.get("group")) for k, b in enumerate(raw.get("boundaries", []))
               if isinstance(b, dict) and b.get("gas") == role]
    if given:
        found = [e for e in entries if e[1] == given]
        if not found:
            raise SceneError(f"study.{role} = {given!r} is not a gas {role} of the scene; its "
                             f"{role}s: {[g for _, g in entries]}")
        return found[0]
    if len(entries) != 1:
        raise SceneError(f"[study] needs the gas {role}: the scene has {len(entries)} "
                         f"({[g for _, g in entries]}); name one with study.{role}")
    return entries[0]


def as_sweep(raw: dict) -> tuple[dict, dict]:
    """(raw as a sweep of the inlet's velocity with the study's probes, the study as
    data); the scene's own checks then run on every run's scene."""
    study = read_table(Study, "study", raw["study"])
    if "sweep" in raw:
        raise SceneError("[study] sweeps the inlet's velocity itself: leave out [sweep] (run "
                         "one study per scene)")
    if "gas" not in raw:
        raise SceneError("[study] analysis = 'fluidisation' needs the gas: add [gas]")
    twice = sorted({f"{u:g}" for u in study.velocities if study.velocities.count(u) > 1})
    if twice:
        raise SceneError(f"study.velocities lists {', '.join(twice)} m/s more than once: give "
                         f"each velocity once")
    k, inlet = _only(raw, "inlet", study.inlet)
    _, outlet = _only(raw, "outlet", study.outlet)
    out = copy.deepcopy(raw)
    del out["study"]
    out["probes"] = list(out.get("probes", [])) + [
        {"name": DROP, "kind": "pressure_drop", "between": [inlet, outlet]},
        {"name": BAND, "kind": "pressure_gradient", "bed_fractions": BAND_FRACTIONS},
        {"name": MEAN_HEIGHT, "kind": "mean_height"},
        {"name": BED_HEIGHT, "kind": "bed_height"},
        {"name": WALLS, "kind": "wall_load"}, {"name": MASS, "kind": "mass"},
        {"name": RISE, "kind": "rise_velocity"}]
    out["sweep"] = {f"boundaries.{k}.velocity": study.velocities}
    return out, {**study.__dict__, "inlet": inlet, "outlet": outlet}


def _series(folder: Path) -> dict[str, np.ndarray]:
    with (folder / "probes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    return {name: np.array([float(r[name]) for r in rows]) for name in rows[0]}


def analyse(sweep, out: Path) -> dict:
    """The study's figures from the sweep's finished runs in `out`
    (gasgrain.analysis.analyse_runs, the paper's study's)."""
    from gasgrain.bed.geometry import VesselGeometry
    from gasgrain.fluidised_bed.results import RunResult

    study = sweep.study
    name, _, scene = sweep.runs[0]
    given = Path(scene.vessel.mesh) if scene.vessel.mesh else None
    # a generator's vessel, or a .geo script's, was meshed into the run's folder
    geometry = VesselGeometry(given if given is not None and given.suffix != ".geo"
                              else out / name / "vessel.msh")
    g = float(np.linalg.norm(scene.vessel.gravity))
    up = -np.asarray(scene.vessel.gravity, float) / g
    (inlet_at, _, area), (outlet_at, _, _) = (geometry.plane(study[k])
                                              for k in ("inlet", "outlet"))
    rho_g, eta = scene.gas.density, scene.gas.viscosity
    column = rho_g * g * float((outlet_at - inlet_at) @ up)  # the quiescent gas's drop
    summary = json.loads((out / name / "summary.json").read_text())
    rho_p = summary["inserted_mass"] / summary["inserted_volume"]
    after = study["sample_after"] or 0.5 * scene.run.duration
    runs, heights = [], []
    for run_name, values, _ in sweep.runs:
        s = _series(out / run_name)
        done = json.loads((out / run_name / "summary.json").read_text())
        w = s["time"] >= after - 1e-12
        height = float(s[BED_HEIGHT][0])  # the settled bed, before the gas moves it
        heights.append(height)
        runs.append(RunResult(
            run_name, float(values[0]), s["time"][w].tolist(),
            ((s[DROP][w] - column) / height).tolist(), (s[BAND][w] - rho_g * g).tolist(),
            (s[MEAN_HEIGHT][w] / s[MEAN_HEIGHT][0] - 1.0).tolist(),
            (s[WALLS][w] / (s[MASS][w] * g)).tolist(), [], [], done["wall_s"],
            {**(done["timing"] or {}), "cpu_s": done["cpu_s"]}, done["present"],
            s[RISE][w].tolist()))
    height = float(np.mean(heights))  # (the same settled bed in every run)
    void = 1.0 - summary["inserted_volume"] / (area * height)
    return {"inlet": study["inlet"], "outlet": study["outlet"], "inlet_area": area,
            "bed_height": height, "void": void, "sauter_diameter": summary["sauter_diameter"],
            "particle_density": rho_p, "sampled_after": after, "band_fractions": BAND_FRACTIONS,
            **analyse_runs(runs, void, summary["sauter_diameter"], rho_p, rho_g, eta, g)}


def write(result: dict, out: Path, title: str, rho_g: float, eta: float) -> list[str]:
    """study.json, study.csv and study.png in `out`; returns the lines to print."""
    from gasgrain.figures import gradient_figure

    (out / "study.json").write_text(json.dumps(result, indent=1))
    with (out / "study.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["inflow_m_s", "gradient_Pa_m", "gradient_std_Pa_m", "band_gradient_Pa_m",
                    "band_gradient_std_Pa_m", "ergun_Pa_m", "expansion", "wall_load_share",
                    "regime"])
        w.writerows(zip(*(result[k] for k in ("inflow", "gradient_mean", "gradient_std",
                                               "band_gradient_mean", "band_gradient_std",
                                               "ergun", "expansion", "wall_load", "regime"))))
    gradient_figure(out / "study.png", {**result, "fine_diameter": result["sauter_diameter"]},
                    rho_g, eta, title=title)
    pct = lambda v: "-" if v is None else f"{100 * v:+.1f} %"  # noqa: E731
    speed = lambda v: "-" if v is None else f"{v:.3g} m/s"  # noqa: E731
    return [f"  bed {result['bed_height'] * 1e3:.1f} mm high, void fraction "
            f"{result['void']:.3f}, d32 {result['sauter_diameter'] * 1e3:.3g} mm",
            f"  packed branch against Ergun: in the bed (15-85 % of its height) "
            f"{pct(result['ergun_error_prelift'])}, the drop per height "
            f"{pct(result['ergun_error_prelift_bed_drop'])}; plateau "
            f"against the buoyant weight {pct(result['plateau_error'])} (every lifted run: "
            f"{pct(result['plateau_error_all_lifted'])})",
            f"  lift-off {speed(result['liftoff_measured'])} (between "
            f"{result['liftoff_bracket']}), Ergun/Eq. 34 "
            f"{speed(result['liftoff_ergun_eq34'])} ({pct(result['liftoff_error'])}), "
            f"Wen & Yu {speed(result['liftoff_wen_yu'])}"]
