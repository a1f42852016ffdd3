"""The fluidisation study of a bed scene (`[study] analysis = "fluidisation"`): the scene
run once at each inlet velocity (a sweep), and from the runs the classic figures of a
fluidised bed, with the definitions of the paper's study (gasgrain.analysis):

- each run's gradient G: the mean pressure drop from the inlet to the outlet over the
  sampled window, less the gas column's weight, per settled bed height H; and its
  in-bed gradient, the drop between planes at 15 % and 85 % of H per their distance,
  less the gas's weight (the paper's study fits that band's slope);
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

from gasgrain.analysis import branches, regime
from gasgrain.bed.model import Study
from gasgrain.correlations import (ergun_gradient, ergun_liftoff_velocity, liftoff_gradient,
                                   wen_yu_velocity)
from gasgrain.scene_schema import SceneError
from gasgrain.tables import read_table

#: The probes every run of the study records (their columns in probes.csv).
DROP, BAND, MEAN_HEIGHT, BED_HEIGHT, WALLS = ("study_drop_Pa", "study_band_drop_Pa",
                                             "study_mean_height_m", "study_bed_height_m",
                                             "study_wall_load_N")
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
        {"name": BAND, "kind": "pressure_drop", "bed_fractions": BAND_FRACTIONS},
        {"name": MEAN_HEIGHT, "kind": "mean_height"},
        {"name": BED_HEIGHT, "kind": "bed_height"},
        {"name": WALLS, "kind": "wall_load"}]
    out["sweep"] = {f"boundaries.{k}.velocity": study.velocities}
    return out, {**study.__dict__, "inlet": inlet, "outlet": outlet}


def _series(folder: Path) -> dict[str, np.ndarray]:
    with (folder / "probes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    return {name: np.array([float(r[name]) for r in rows]) for name in rows[0]}


def analyse(sweep, out: Path) -> dict:
    """The study's figures from the sweep's finished runs in `out`."""
    from gasgrain.bed.geometry import VesselGeometry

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
    d = summary["sauter_diameter"]
    after = study["sample_after"] or 0.5 * scene.run.duration
    weight = summary["inserted_mass"] * g
    bottom, top = summary["bed_span"]
    band_span = (BAND_FRACTIONS[1] - BAND_FRACTIONS[0]) * (top - bottom)
    velocities, gradient, spread, expansion, heights, walls = [], [], [], [], [], []
    band, band_spread = [], []
    for run_name, values, _ in sweep.runs:
        s = _series(out / run_name)
        window = s["time"] >= after - 1e-12
        height = float(s[BED_HEIGHT][0])  # the settled bed, before the gas moves it
        per_height = (s[DROP][window] - column) / height
        in_bed = s[BAND][window] / band_span - rho_g * g  # less the gas's own weight
        velocities.append(float(values[0]))
        heights.append(height)
        gradient.append(float(np.nanmean(per_height)))
        spread.append(float(np.nanstd(per_height)))
        band.append(float(np.nanmean(in_bed)))
        band_spread.append(float(np.nanstd(in_bed)))
        expansion.append(float(np.mean(s[MEAN_HEIGHT][window]) / s[MEAN_HEIGHT][0] - 1.0))
        walls.append(float(np.mean(s[WALLS][window])) / weight)
    height = float(np.mean(heights))  # (the same settled bed in every run)
    void = 1.0 - summary["inserted_volume"] / (area * height)
    u, grad = np.array(velocities), np.array(gradient)
    ergun = np.array([ergun_gradient(void, x, d, rho_g, eta) for x in u])
    regimes = [regime(e, w) for e, w in zip(expansion, walls)]
    line = liftoff_gradient(void, rho_p, rho_g, g)
    b = branches(grad, ergun, regimes, line, void, d, rho_g, eta)
    packed = b["packed"]
    predicted = ergun_liftoff_velocity(void, d, rho_p, rho_g, eta, g)
    error = lambda v: None if v is None else v / predicted - 1.0  # noqa: E731
    return {
        "inlet": study["inlet"], "outlet": study["outlet"], "inlet_area": area,
        "bed_height": height, "void": void, "sauter_diameter": d, "particle_density": rho_p,
        "sampled_after": after, "inflow": u.tolist(), "gradient_mean": gradient,
        "gradient_std": spread, "band_fractions": BAND_FRACTIONS, "band_gradient_mean": band,
        "band_gradient_std": band_spread, "ergun": ergun.tolist(), "expansion": expansion,
        "wall_load": walls, "regime": regimes, "liftoff_gradient": line,
        "ergun_scale": b["c"],
        "ergun_error_prelift": (float(np.mean(np.array(band)[packed] / ergun[packed] - 1.0))
                                if packed.any() else None),
        "ergun_error_prelift_bed_drop": (float(np.mean(grad[packed] / ergun[packed] - 1.0))
                                         if packed.any() else None),
        **{k: b[k] for k in ("plateau_error", "plateau_error_all_lifted", "liftoff_measured",
                             "liftoff_measured_all_lifted")},
        "liftoff_bracket": ([float(u[packed].max()), float(u[~packed].min())]
                            if packed.any() and (~packed).any() else None),
        "liftoff_ergun_eq34": predicted,
        "liftoff_wen_yu": wen_yu_velocity(d, rho_p, rho_g, eta, g),
        "liftoff_error": error(b["liftoff_measured"]),
        "liftoff_error_all_lifted": error(b["liftoff_measured_all_lifted"])}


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
