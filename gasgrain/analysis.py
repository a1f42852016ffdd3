"""From the runs of one case to the paper's figures of merit.

Lift-off, one definition throughout: the packed points (mean gradient below 85 % of
the Eq. 34 line) fix the scale c of the measured packed branch against Ergun's
curve, c = sum(g_i E_i) / sum(E_i^2); the fluidised points (the rest) give the
plateau P, their mean gradient; the measured lift-off velocity is where c x Ergun
reaches P. It needs at least one point on each side, else it is reported as None.
"""

from __future__ import annotations

import math

import numpy as np

from gasgrain.correlations import (ergun_gradient, ergun_liftoff_velocity, liftoff_gradient,
                                   wen_yu_velocity)

PACKED_BELOW = 0.85  # fraction of the lift-off line that separates packed from fluidised


def analyse_case(case, packing: dict, runs: list, scene: dict) -> dict:
    """Figures of merit of one case from its runs (gasgrain.fluidised_bed.RunResult)."""
    gas, rho_p = scene["gas"], scene["particles"]["density"]
    rho_g, eta = gas["density"], gas["viscosity"]
    d_f = case.fine_diameter
    void = 1.0 - packing["bulk"]
    runs = sorted(runs, key=lambda r: r.inflow)
    u = np.array([r.inflow for r in runs])
    mean = np.array([r.mean for r in runs])
    ergun = np.array([ergun_gradient(void, x, d_f, rho_g, eta) for x in u])
    line = liftoff_gradient(void, rho_p, rho_g)
    packed = mean < PACKED_BELOW * line
    fluid = ~packed
    measured = None
    if packed.any() and fluid.any():
        c = float(np.sum(mean[packed] * ergun[packed]) / np.sum(ergun[packed] ** 2))
        plateau = float(mean[fluid].mean())
        solid = 1.0 - void
        a = c * 150.0 * eta * solid ** 2 / (void ** 3 * d_f ** 2)
        b = c * 1.75 * rho_g * solid / (void ** 3 * d_f)
        measured = (-a + math.sqrt(a * a + 4.0 * b * plateau)) / (2.0 * b)
    predicted = ergun_liftoff_velocity(void, d_f, rho_p, rho_g, eta)
    return {
        "case": case.name, "diameter": case.diameter, "fine_diameter": d_f,
        "scale": case.scale, "n": packing["n"], "eps_bed": packing["bed"],
        "eps_bulk": packing["bulk"], "void": void,
        "inflow": u.tolist(), "gradient_mean": mean.tolist(),
        "gradient_std": [r.std for r in runs], "ergun": ergun.tolist(),
        "liftoff_gradient": line,
        "ergun_error_prelift": (float(np.mean(mean[packed] / ergun[packed] - 1.0))
                                if packed.any() else None),
        "plateau_error": float(mean[fluid].mean() / line - 1.0) if fluid.any() else None,
        "liftoff_measured": measured,
        "liftoff_ergun_eq34": predicted,
        "liftoff_wen_yu": wen_yu_velocity(d_f, rho_p, rho_g, eta),
        "liftoff_error": None if measured is None else measured / predicted - 1.0,
        "wall_s": float(sum(r.wall_s for r in runs)),
        "particle_steps": int(sum(r.timing["particle_steps"] for r in runs)),
    }
