"""Reference values for the contact-model tests, computed here without the code under test.

Hertz impact (Hertz 1882; Johnson 1985, Contact Mechanics, sec. 11.4): m* d'' = -K d^(3/2),
K = (4/3) E* sqrt(R*). Energy conservation gives the largest overlap
d_max = (5 m* v^2 / (4 K))^(2/5) and the duration
t_c = 2 (d_max / v) int_0^1 du / sqrt(1 - u^(5/2)) = C (m* / K)^(2/5) v^(-1/5).
With Tsuji damping (Tsuji, Tanaka & Ishida 1992, Powder Technol. 71:239),
C_n = eta sqrt(m* S_n), S_n = dF/dd, the scaled impact x'' = -x^(3/2) - eta sqrt(3/2) x^(1/4) x'
(x in units of (m* v^2 / K)^(2/5), time in that over v) depends on eta alone, so the rebound
does not depend on the speed; tsuji_impact integrates it here (fourth-order Runge-Kutta).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np


def sphere_mass(radius: float, density: float) -> float:
    return density * 4.0 / 3.0 * math.pi * radius ** 3


def harmonic_mean(a: float, b: float) -> float:
    """2ab/(a+b), 0 when either is 0 (the pair mixing rule of the contact layer)."""
    return 0.0 if a == 0.0 or b == 0.0 else 2.0 * a * b / (a + b)


def effective_youngs(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """E* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) (Johnson 1985, Eq. 4.22)."""
    return 1.0 / ((1.0 - nu1 ** 2) / e1 + (1.0 - nu2 ** 2) / e2)


def effective_shear(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """G* = 1 / ((2 - nu1)/G1 + (2 - nu2)/G2), G = E / (2 (1 + nu)) (Mindlin 1949; Di Renzo
    & Di Maio 2004, Chem. Eng. Sci. 59:525)."""
    g1, g2 = e1 / (2.0 * (1.0 + nu1)), e2 / (2.0 * (1.0 + nu2))
    return 1.0 / ((2.0 - nu1) / g1 + (2.0 - nu2) / g2)


def hertz_stiffness(e_star: float, r_eff: float) -> float:
    """K of F = K d^(3/2)."""
    return 4.0 / 3.0 * e_star * math.sqrt(r_eff)


@lru_cache(maxsize=None)
def hertz_duration_constant() -> float:
    """C = 2 (5/4)^(2/5) int_0^1 du / sqrt(1 - u^(5/2)) by Gauss-Legendre quadrature after
    u = 1 - w^2, which removes the inverse square-root end point (3.21807)."""
    w, weights = np.polynomial.legendre.leggauss(80)
    w, weights = 0.5 * (w + 1.0), 0.5 * weights  # onto [0, 1]
    one_minus = -np.expm1(2.5 * np.log1p(-w * w))  # 1 - (1 - w^2)^(5/2), no cancellation
    integral = float(np.sum(weights * 2.0 * w / np.sqrt(one_minus)))
    return 2.0 * 1.25 ** 0.4 * integral


def hertz_elastic_impact(m_eff: float, stiffness: float, v: float) -> dict:
    """Duration, largest overlap and peak force of an undamped Hertz impact at speed v."""
    d_max = (5.0 * m_eff * v * v / (4.0 * stiffness)) ** 0.4
    return {"duration": hertz_duration_constant() * (m_eff / stiffness) ** 0.4 * v ** -0.2,
            "overlap": d_max, "force": stiffness * d_max ** 1.5}


def _scaled_impacts(eta: np.ndarray, h: float = 1e-3):
    """Rebound, duration (until the clamped force vanishes) and peak force of the scaled
    Tsuji impact for each eta (vectorised RK4; the crossing interpolated linearly).
    Step h = 1e-3 is converged to 2e-6 in e and t (halving h changes them by 1e-6)."""
    c = np.asarray(eta, float) * math.sqrt(1.5)

    def force(x, v):
        xp = np.maximum(x, 0.0)
        return xp ** 1.5 + c * xp ** 0.25 * v

    def acc(x, v):
        return -np.maximum(force(x, v), 0.0)

    x, v = np.zeros_like(c), np.ones_like(c)
    f_prev = np.zeros_like(c)
    done = np.zeros(c.shape, bool)
    e, tc, fmax = (np.full_like(c, np.nan) for _ in range(3))
    peak = np.zeros_like(c)
    t = 0.0
    while not done.all():
        k1x, k1v = v, acc(x, v)
        k2x, k2v = v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v)
        k3x, k3v = v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v)
        k4x, k4v = v + h * k3v, acc(x + h * k3x, v + h * k3v)
        xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
        vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t += h
        fn = np.where(xn > 0.0, force(xn, vn), -1.0)
        end = ~done & (fn <= 0.0)
        if end.any():
            # the force crosses zero (damped) or the overlap does (undamped)
            s = np.where(xn[end] <= 0.0, x[end] / (x[end] - xn[end]),
                         f_prev[end] / (f_prev[end] - fn[end]))
            tc[end] = t - h + s * h
            e[end] = -(v[end] + s * (vn[end] - v[end]))
            fmax[end] = peak[end]
            done |= end
        peak = np.maximum(peak, fn)
        x, v, f_prev = xn, vn, fn
    return e, tc, fmax


TSUJI_ETA = np.linspace(0.0, 1.5, 151)  # e from 1 down to 0.22


@lru_cache(maxsize=None)
def _tsuji_table():
    return _scaled_impacts(TSUJI_ETA)


def tsuji_eta(e: float) -> float:
    """eta of the Tsuji form that rebounds with e (a cubic through the four nearest
    table points, as in tsuji_impact)."""
    rebound = _tsuji_table()[0]
    near = np.argsort(np.abs(rebound - e))[:4]
    return float(np.polyval(np.polyfit(rebound[near], TSUJI_ETA[near], 3), e))


def tsuji_impact(e: float) -> dict:
    """Scaled duration and peak force of the Tsuji-damped Hertz impact rebounding with e:
    t_c = duration (m*/K)^(2/5) v^(-1/5), F_max = force m* v^2 / (m* v^2/K)^(2/5).
    A cubic through the four table points nearest e (spacing 0.01 in eta: the
    interpolation error is far below the 2e-6 of the integration)."""
    rebound, duration, force = _tsuji_table()
    near = np.argsort(np.abs(rebound - e))[:4]
    return {"duration": float(np.polyval(np.polyfit(rebound[near], duration[near], 3), e)),
            "force": float(np.polyval(np.polyfit(rebound[near], force[near], 3), e))}
