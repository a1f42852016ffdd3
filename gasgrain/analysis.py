"""From the runs of one case to the paper's figures of merit.

Two gradients per run (gasgrain.fluidised_bed): the bed's pressure drop per settled
height G (a global balance: compared with the lift-off line, Eq. 34) and the in-bed
slope (a local law: compared with Ergun, Eq. 33, in the packed runs).

Lift-off, one definition throughout: a run is fluidised when the particles' mean
height rose by more than 1 % (a packed bed below lift-off moves < 0.2 %, a lifted
one > 10 % in the demo); the packed runs fix the scale c of the measured packed
branch against Ergun's curve, c = sum(g_i E_i) / sum(E_i^2); the fluidised runs give
the plateau P, their mean G; the measured lift-off velocity is where c x Ergun
reaches P (c fitted to G of the packed runs, so both sides use one measure). It needs
at least one run on each side, else it is None.

Eq. 34 assumes the walls carry none of the fluidised bed's weight. In the paper's box
an expanded bed presses on the lid and the gas then carries that too, so each case
also reports the plateau and lift-off from its wall-free fluidised runs alone (walls'
share within WALL_FREE of the bed weight), beside the figures from all of them.
"""

from __future__ import annotations

import math

import numpy as np

from gasgrain.correlations import (ergun_gradient, ergun_liftoff_velocity, liftoff_gradient,
                                   wen_yu_velocity)

FLUIDISED_ABOVE = 0.01  # relative rise of the mean particle height
WALL_FREE = 0.05  # |walls' share of the bed weight| of a wall-free fluidised run


def liftoff_velocity(c: float, plateau: float, void: float, d: float, rho_g: float,
                     eta: float) -> float:
    """Inflow at which c x Ergun (Eq. 33) reaches `plateau` [m/s]."""
    solid = 1.0 - void
    a = c * 150.0 * eta * solid ** 2 / (void ** 3 * d ** 2)
    b = c * 1.75 * rho_g * solid / (void ** 3 * d)
    return (-a + math.sqrt(a * a + 4.0 * b * plateau)) / (2.0 * b)


def analyse_case(case, packing: dict, runs: list, scene: dict) -> dict:
    """Figures of merit of one case from its runs (gasgrain.fluidised_bed.RunResult)."""
    gas, rho_p = scene["gas"], scene["particles"]["density"]
    rho_g, eta = gas["density"], gas["viscosity"]
    d_f = case.fine_diameter
    void = 1.0 - packing["bulk"]
    runs = sorted(runs, key=lambda r: r.inflow)
    u = np.array([r.inflow for r in runs])
    mean = np.array([r.mean for r in runs])
    band = np.array([r.band_mean for r in runs])
    walls = np.array([np.mean(r.wall_load) for r in runs])  # fraction of the bed weight
    ergun = np.array([ergun_gradient(void, x, d_f, rho_g, eta) for x in u])
    line = liftoff_gradient(void, rho_p, rho_g)
    expansion = np.array([np.mean(r.expansion) for r in runs])
    fluid = expansion > FLUIDISED_ABOVE
    packed = ~fluid
    free = fluid & (np.abs(walls) < WALL_FREE)
    measured = measured_free = None
    if packed.any() and fluid.any():
        c = float(np.sum(mean[packed] * ergun[packed]) / np.sum(ergun[packed] ** 2))
        measured = liftoff_velocity(c, float(mean[fluid].mean()), void, d_f, rho_g, eta)
        if free.any():
            measured_free = liftoff_velocity(c, float(mean[free].mean()), void, d_f, rho_g, eta)
    predicted = ergun_liftoff_velocity(void, d_f, rho_p, rho_g, eta)
    return {
        "case": case.name, "diameter": case.diameter, "fine_diameter": d_f,
        "scale": case.scale, "n": packing["n"], "eps_bed": packing["bed"],
        "eps_bulk": packing["bulk"], "void": void,
        "inflow": u.tolist(), "gradient_mean": mean.tolist(),
        "gradient_std": [r.std for r in runs], "band_gradient_mean": band.tolist(),
        "band_gradient_std": [r.band_std for r in runs], "ergun": ergun.tolist(),
        "expansion": expansion.tolist(), "fluidised": fluid.tolist(),
        "liftoff_gradient": line,
        "ergun_error_prelift": (float(np.mean(band[packed] / ergun[packed] - 1.0))
                                if packed.any() else None),
        "ergun_error_prelift_bed_drop": (float(np.mean(mean[packed] / ergun[packed] - 1.0))
                                         if packed.any() else None),
        "plateau_error": float(mean[fluid].mean() / line - 1.0) if fluid.any() else None,
        "plateau_error_wall_free": float(mean[free].mean() / line - 1.0) if free.any() else None,
        "wall_free_inflows": u[free].tolist(),
        # the walls' share of the bed weight (+: the lid holds the bed down, -: floor
        # and side walls carry part of it) and the momentum balance it closes,
        # Delta p A = W + wall loads (residual: bed acceleration, sampling)
        "wall_load": walls.tolist(),
        "wall_load_fluidised": float(walls[fluid].mean()) if fluid.any() else None,
        "momentum_balance_error": (mean / line - walls - 1.0).tolist(),
        "liftoff_measured": measured,
        # definition-free: the inflows between which the bed started to expand
        "liftoff_bracket": ([float(u[packed].max()), float(u[fluid].min())]
                            if packed.any() and fluid.any() else None),
        "liftoff_ergun_eq34": predicted,
        "liftoff_wen_yu": wen_yu_velocity(d_f, rho_p, rho_g, eta),
        "liftoff_error": None if measured is None else measured / predicted - 1.0,
        "liftoff_measured_wall_free": measured_free,
        "liftoff_error_wall_free": (None if measured_free is None
                                    else measured_free / predicted - 1.0),
        "wall_s": float(sum(r.wall_s for r in runs)),
        # CPU seconds of all ranks (what another process's load does not inflate);
        # None where a run was recorded before runs kept them
        "cpu_s": (float(sum(r.timing["cpu_s"] for r in runs))
                  if all("cpu_s" in r.timing for r in runs) else None),
        "particle_steps": int(sum(r.timing["particle_steps"] for r in runs)),
    }
