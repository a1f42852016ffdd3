"""From the runs of one case to the paper's figures of merit.

Two gradients per run (gasgrain.fluidised_bed): the bed's pressure drop per settled
height G (a global balance: compared with the lift-off line, Eq. 34) and the in-bed
slope (a local law: compared with Ergun, Eq. 33, in the packed runs).

Each run falls in one regime, one definition throughout:
- packed: the particles' mean height rose by at most 1 % (a packed bed below lift-off
  moves < 0.2 %, a lifted one > 10 % in the demo);
- fluidised: it rose by more, and the walls carry under WALL_FREE of the bed's weight
  (time mean): the gas carries the bed, Eq. 34's premise;
- held by the walls: it rose, but the walls carry more. In the paper's box an
  expanded bed slugs into the closed top and is pinned there (a share > 0); the gas
  then carries the lid's push too, a packed bed again in upward flow, not a
  fluidised one.
The packed runs fix the scale c of the measured packed branch against Ergun's curve,
c = sum(g_i E_i) / sum(E_i^2); the fluidised runs give the plateau P, their mean G;
the measured lift-off velocity is where c x Ergun reaches P (c fitted to G of the
packed runs, so both sides use one measure). It needs at least one run on each side,
else it is None. The plateau and lift-off of every lifted run (wall-held ones
included) are reported beside them.

Each run's momentum balance over its sampled window, Delta p A = W + wall loads +
M dv/dt, is checked: the inertia term is the change of the centre of mass's vertical
velocity over the window, which is what keeps a short run's mean G off the weight
while its bed still rises and falls back as a plug.
"""

from __future__ import annotations

import math

import numpy as np

from gasgrain.correlations import (G, ergun_gradient, ergun_liftoff_velocity,
                                   liftoff_gradient, wen_yu_velocity)
from gasgrain.materials import bed_density
from gasgrain.scene_model import StudyScene

FLUIDISED_ABOVE = 0.01  # relative rise of the mean particle height
WALL_FREE = 0.05  # |walls' share of the bed weight| below which the gas carries the bed


def liftoff_velocity(c: float, plateau: float, void: float, d: float, rho_g: float,
                     eta: float) -> float:
    """Inflow at which c x Ergun (Eq. 33) reaches `plateau` [m/s]."""
    solid = 1.0 - void
    a = c * 150.0 * eta * solid ** 2 / (void ** 3 * d ** 2)
    b = c * 1.75 * rho_g * solid / (void ** 3 * d)
    return (-a + math.sqrt(a * a + 4.0 * b * plateau)) / (2.0 * b)


def branches(gradient: np.ndarray, ergun: np.ndarray, regimes: list[str], line: float,
             void: float, d: float, rho_g: float, eta: float) -> dict:
    """The packed branch's scale c against Ergun (None without a packed run), and the
    plateau error against the lift-off line and the measured lift-off velocity of the
    fluidised runs and of every lifted one (None where there is none)."""
    packed, fluid = (np.array([r == name for r in regimes], dtype=bool)
                     for name in ("packed", "fluidised"))
    c = (float(np.sum(gradient[packed] * ergun[packed]) / np.sum(ergun[packed] ** 2))
         if packed.any() else None)

    def plateau_and_liftoff(which):
        if not which.any():
            return None, None
        plateau = float(gradient[which].mean())
        u_lift = None if c is None else liftoff_velocity(c, plateau, void, d, rho_g, eta)
        return plateau / line - 1.0, u_lift

    (fluid_error, fluid_lift), (lifted_error, lifted_lift) = (
        plateau_and_liftoff(which) for which in (fluid, ~packed))
    return {"packed": packed, "fluid": fluid, "c": c, "plateau_error": fluid_error,
            "liftoff_measured": fluid_lift, "plateau_error_all_lifted": lifted_error,
            "liftoff_measured_all_lifted": lifted_lift}


def regime(expansion: float, walls: float) -> str:
    if expansion <= FLUIDISED_ABOVE:
        return "packed"
    if abs(walls) < WALL_FREE:
        return "fluidised"
    return "held by the lid" if walls > 0 else "held by the floor and walls"


def inertia_share(run, g: float = G) -> float | None:
    """M dv/dt over the run's sampled window, as a fraction of the bed weight (None for
    a run recorded without the centre of mass's velocity)."""
    t, v = run.times, run.rise_velocity
    if len(v) != len(t) or len(t) < 2 or not (math.isfinite(v[0]) and math.isfinite(v[-1])):
        return None
    return (v[-1] - v[0]) / (g * (t[-1] - t[0]))


def analyse_case(case, packing: dict, runs: list, scene: StudyScene) -> dict:
    """Figures of merit of one case from its runs (gasgrain.fluidised_bed.RunResult)."""
    return {"case": case.name, "diameter": case.diameter, "fine_diameter": case.fine_diameter,
            "scale": case.scale, "n": packing["n"], "eps_bed": packing["bed"],
            "eps_bulk": packing["bulk"], "void": 1.0 - packing["bulk"],
            **analyse_runs(runs, 1.0 - packing["bulk"], case.fine_diameter, bed_density(scene),
                           scene.gas.density, scene.gas.viscosity)}


def analyse_runs(runs: list, void: float, d_f: float, rho_p: float, rho_g: float, eta: float,
                 g: float = G) -> dict:
    """Figures of merit of a bed's runs at several inflows (gasgrain.fluidised_bed.
    RunResult): a bed of void fraction `void`, particles of density rho_p whose drag is
    that of diameter d_f, in a gas of density rho_g and viscosity eta."""
    runs = sorted(runs, key=lambda r: r.inflow)
    u = np.array([r.inflow for r in runs])
    mean = np.array([r.mean for r in runs])
    band = np.array([r.band_mean for r in runs])
    walls = np.array([np.mean(r.wall_load) for r in runs])  # fraction of the bed weight
    inertia = [inertia_share(r, g) for r in runs]
    ergun = np.array([ergun_gradient(void, x, d_f, rho_g, eta) for x in u])
    line = liftoff_gradient(void, rho_p, rho_g, g)
    expansion = np.array([np.mean(r.expansion) for r in runs])
    regimes = [regime(e, w) for e, w in zip(expansion, walls)]
    b = branches(mean, ergun, regimes, line, void, d_f, rho_g, eta)
    packed, fluid, lifted = b["packed"], b["fluid"], ~b["packed"]
    predicted = ergun_liftoff_velocity(void, d_f, rho_p, rho_g, eta, g)
    plateau_error, measured = b["plateau_error"], b["liftoff_measured"]
    plateau_error_lifted, measured_lifted = (b["plateau_error_all_lifted"],
                                             b["liftoff_measured_all_lifted"])
    error = lambda v: None if v is None else v / predicted - 1.0  # noqa: E731
    return {
        "inflow": u.tolist(), "gradient_mean": mean.tolist(),
        "gradient_std": [r.std for r in runs], "band_gradient_mean": band.tolist(),
        "band_gradient_std": [r.band_std for r in runs], "ergun": ergun.tolist(),
        "expansion": expansion.tolist(), "regime": regimes,
        "sampled_window": [[r.times[0], r.times[-1]] if r.times else None for r in runs],
        "liftoff_gradient": line,
        "ergun_scale": b["c"],  # the packed branch's scale c against Ergun's curve
        "ergun_error_prelift": (float(np.mean(band[packed] / ergun[packed] - 1.0))
                                if packed.any() else None),
        "ergun_error_prelift_bed_drop": (float(np.mean(mean[packed] / ergun[packed] - 1.0))
                                         if packed.any() else None),
        "plateau_error": plateau_error,
        "fluidised_inflows": u[fluid].tolist(),
        "plateau_error_all_lifted": plateau_error_lifted,
        # the walls' share of the bed weight (+: the lid holds the bed down, -: floor
        # and side walls carry part of it), the bed's inertia over the sampled window,
        # and the momentum balance they close, Delta p A = W + wall loads + M dv/dt
        # (residual: sampling, the gas's own momentum)
        "wall_load": walls.tolist(),
        "inertia": inertia,
        "momentum_balance_error": [float(m / line - w - (i or 0.0) - 1.0)
                                   for m, w, i in zip(mean, walls, inertia)],
        "liftoff_measured": measured,
        # definition-free: the inflows between which the bed started to expand
        "liftoff_bracket": ([float(u[packed].max()), float(u[lifted].min())]
                            if packed.any() and lifted.any() else None),
        "liftoff_ergun_eq34": predicted,
        "liftoff_wen_yu": wen_yu_velocity(d_f, rho_p, rho_g, eta, g),
        "liftoff_error": error(measured),
        "liftoff_measured_all_lifted": measured_lifted,
        "liftoff_error_all_lifted": error(measured_lifted),
        "wall_s": float(sum(r.wall_s for r in runs)),
        # CPU seconds of all ranks (what another process's load does not inflate);
        # None where a run was recorded before runs kept them
        "cpu_s": (float(sum(r.timing["cpu_s"] for r in runs))
                  if all("cpu_s" in r.timing for r in runs) else None),
        "particle_steps": int(sum(r.timing["particle_steps"] for r in runs)),
    }
