"""Drag laws of the core against values computed by hand from the published formulas
(the reference sheet's forms), and their limits.

Di Felice (1994): C_d = (0.63 + 4.8/sqrt(Re))^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2/2),
  F = 1/2 C_d rho A |u| u eps^(2 - chi), Re = rho eps |u| d / eta.
Gidaspow: Ergun (eps <= 0.8) / Wen-Yu, F = beta V u / phi.
Beetstra-van der Hoef-Kuipers (2007): F = 3 pi eta d eps F* u.
"""

import math

import numpy as np
import pytest

from dem_core import _core

RHO, ETA, D = 1.2, 1.8e-5, 0.004
LAWS = {"di_felice": 0, "gidaspow": 1, "beetstra": 2}


def core(law, u, eps, d=D):
    return np.asarray(_core.DemSystem.fine_drag(LAWS[law], np.array([0.0, u, 0.0]), eps, d, RHO, ETA))[1]


def by_hand(law, u, eps, d=D):
    re = RHO * eps * u * d / ETA
    phi = 1 - eps
    if law == "di_felice":
        cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
        chi = 3.7 - 0.65 * math.exp(-(1.5 - math.log10(re)) ** 2 / 2)
        return 0.5 * cd * RHO * math.pi * d * d / 4 * u * u * eps ** (2 - chi)
    if law == "gidaspow":
        if eps <= 0.8:
            b = 150 * phi * ETA / (eps * d * d) + 1.75 * RHO * u / d
        else:
            cd = 24 / re * (1 + 0.15 * re ** 0.687) if re < 1000 else 0.44
            b = 0.75 * cd * eps * RHO * u * eps ** -2.65 / d
        return b * math.pi * d ** 3 / 6 * u
    f = (10 * phi / eps ** 2 + eps ** 2 * (1 + 1.5 * math.sqrt(phi))
         + 0.413 * re / (24 * eps ** 2) * (1 / eps + 3 * eps * phi + 8.4 * re ** -0.343)
         / (1 + 10 ** (3 * phi) * re ** (-(1 + 4 * phi) / 2)))
    return 3 * math.pi * ETA * d * eps * f * u


@pytest.mark.parametrize("law", sorted(LAWS))
@pytest.mark.parametrize("u, eps", [(0.05, 0.4), (0.5, 0.45), (2.0, 0.7), (1.0, 0.9), (5.0, 1.0)])
def test_matches_hand_computation(law, u, eps):
    assert core(law, u, eps) == pytest.approx(by_hand(law, u, eps), rel=1e-12)


def test_single_sphere_limits():
    """eps = 1, Re -> 0 (here 3e-6): Gidaspow/Wen-Yu and Beetstra give Stokes'
    3 pi eta d u; Di Felice's C_d -> 4.8^2/Re gives 2.88 pi eta d u, 4 % under Stokes
    (a known property of its C_d; its 2 x 0.63 x 4.8/sqrt(Re) term adds 0.05 % here)."""
    u = 1e-8
    stokes = 3 * math.pi * ETA * D * u
    assert core("gidaspow", u, 1.0) == pytest.approx(stokes, rel=1e-2)
    assert core("beetstra", u, 1.0) == pytest.approx(stokes, rel=1e-2)
    assert core("di_felice", u, 1.0) == pytest.approx(2.88 / 3 * stokes, rel=2e-2)


def test_no_relative_velocity_no_drag():
    assert _core.DemSystem.fine_drag(0, np.zeros(3), 0.5, D, RHO, ETA).tolist() == [0.0, 0.0, 0.0]
