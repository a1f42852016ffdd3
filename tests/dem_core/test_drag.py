"""The drag laws of the core against their published forms and physical limits.

Nothing here re-implements the core's formulas: each law is probed from outside
(the force on one sphere, dem_core.simulation.fine_drag) and compared with numbers
that come from the source papers or from physics the law must reproduce.

Di Felice (1994): at eps = 1 its drag coefficient is Dallavalle's (1948)
  C_d = (0.63 + 4.8 / sqrt(Re))^2, checked at Re = 1, 100, 10^4 where it is a
  short decimal, and its limits: Stokes (C_d Re -> 4.8^2 = 23.04, 4 % under 24)
  and Newton's regime (C_d ~ 0.44). Its voidage function eps^-chi at fixed Re, with
  chi(Re) = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2): chi is read off the ratio of two
  forces at the same particle Reynolds number and checked where it has known values
  (3.05 at its minimum, Re = 10^1.5; 3.7 - 0.65 e^-1/2 one decade either side;
  3.7 in the viscous and inertial limits).
Gidaspow (1994): below eps = 0.8 the drag of a fixed bed carries Ergun's (1952)
  pressure gradient; above, Wen & Yu (1966): the isolated sphere's drag at the
  superficial velocity times eps^-3.65, the isolated sphere following
  Schiller & Naumann (1933) (C_d = 27.6 at Re = 1, 24/Re as Re -> 0) and Newton's
  0.44 above Re = 1000.
Beetstra, van der Hoef & Kuipers (2007): Stokes' drag for one sphere at Re -> 0,
  the Carman-Kozeny gradient (K = 180, the constant of its first term) in a dense
  bed at Re -> 0, and the standard drag curve (Schiller-Naumann) for one sphere at
  Re <= 10 within its fit's accuracy.
Relative tolerances of 1e-12 are round-off: the numbers compared are equal in exact
arithmetic (measured: below 1e-15). The others are stated where they are used.
"""

import math

import numpy as np
import pytest

from dem_core.simulation import fine_drag

RHO, ETA, D = 1.2, 1.8e-5, 0.004


def force(law: str, u: float, eps: float, d: float = D) -> float:
    """|F| on a sphere of diameter d at slip u [m/s] (along y) and gas fraction eps."""
    return float(np.linalg.norm(fine_drag(law, (0.0, u, 0.0), eps, d, RHO, ETA)))


def slip_at(re: float, eps: float, d: float = D) -> float:
    """The slip velocity that makes the particle Reynolds number rho eps u d / eta = re."""
    return re * ETA / (RHO * eps * d)


def drag_coefficient(law: str, re: float, d: float = D) -> float:
    """C_d = F / (1/2 rho u^2 pi d^2 / 4) of one sphere in unbounded gas (eps = 1)."""
    u = slip_at(re, 1.0, d)
    return force(law, u, 1.0, d) / (0.5 * RHO * u * u * math.pi * d * d / 4)


def ergun(eps: float, u_sup: float, d: float = D) -> float:
    """Ergun's -dp/dy [Pa/m] through a fixed bed (void fraction form)."""
    return (150 * ETA * (1 - eps) ** 2 * u_sup / (eps ** 3 * d ** 2)
            + 1.75 * RHO * (1 - eps) * u_sup ** 2 / (eps ** 3 * d))


def bed_gradient(law: str, eps: float, u: float, d: float = D) -> float:
    """-dp/dy that the drag of a uniform fixed bed carries: n F / eps (the gas's
    momentum balance, eps dp/dy = -n F, with n = (1 - eps) / V_p spheres per volume)."""
    n = (1 - eps) / (math.pi * d ** 3 / 6)
    return n * force(law, u, eps, d) / eps


# Di Felice

@pytest.mark.parametrize("re, cd", [(1.0, 29.4849), (100.0, 1.2321), (1e4, 0.459684)])
def test_di_felice_single_sphere_is_dallavalle(re, cd):
    """(0.63 + 4.8)^2, (0.63 + 0.48)^2, (0.63 + 0.048)^2: exact decimals."""
    assert drag_coefficient("di_felice", re) == pytest.approx(cd, rel=1e-12)


def test_di_felice_limits_of_the_drag_curve():
    """Re = 1e-6: C_d Re = (4.8 + 0.63 sqrt(Re))^2 is Stokes' 24 x 0.96 (Dallavalle's
    known low-Re limit) up to 2 x 0.63 sqrt(Re) / 4.8 = 2.6e-4: bound 1e-3 (measured 2.6e-4).
    Re = 10^4 and 10^5, Newton's regime: C_d within 10 % of 0.44 (Dallavalle gives
    +4.5 % and -5.4 %; the standard drag curve itself wanders by about that much)."""
    assert drag_coefficient("di_felice", 1e-6) * 1e-6 == pytest.approx(0.96 * 24, rel=1e-3)
    for re in (1e4, 1e5):
        assert drag_coefficient("di_felice", re) == pytest.approx(0.44, rel=0.10)


@pytest.mark.parametrize("re, chi", [
    (10 ** 1.5, 3.05),                                  # the minimum: 3.7 - 0.65
    (10 ** 0.5, 3.7 - 0.65 * math.exp(-0.5)),           # one decade below ...
    (10 ** 2.5, 3.7 - 0.65 * math.exp(-0.5)),           # ... and above: symmetric in log Re
    (1e-3, 3.7), (1e6, 3.7)])                           # viscous and inertial limits
def test_di_felice_voidage_exponent(re, chi):
    """At a fixed Re (u = Re eta / (rho eps d)) the force goes as u^2 eps^(2 - chi) =
    const x eps^-chi, so chi = -ln(F1 / F2) / ln(eps1 / eps2). At the limits the
    Gaussian term is 0.65 exp(-4.5^2/2) = 2.6e-5: bound 1e-4 there, round-off
    elsewhere (1e-10: the logarithm of a force ratio loses a few digits)."""
    e1, e2 = 0.5, 0.9
    f1, f2 = force("di_felice", slip_at(re, e1), e1), force("di_felice", slip_at(re, e2), e2)
    measured = -math.log(f1 / f2) / math.log(e1 / e2)
    assert measured == pytest.approx(chi, abs=1e-4 if chi == 3.7 else 1e-10)


# Gidaspow

@pytest.mark.parametrize("eps", [0.4, 0.6, 0.8])
@pytest.mark.parametrize("u", [0.05, 0.5, 3.0])
def test_gidaspow_dense_bed_carries_ergun(eps, u):
    """Viscous (u = 0.05 m/s) to inertial (3 m/s) flow through a bed of void 0.4-0.8:
    the bed's drag, n F / eps, is Ergun's gradient at the superficial U = eps u."""
    assert bed_gradient("gidaspow", eps, u) == pytest.approx(ergun(eps, eps * u), rel=1e-12)


@pytest.mark.parametrize("eps", [0.85, 0.9, 0.99])
@pytest.mark.parametrize("u", [0.01, 1.0, 20.0])
def test_gidaspow_dilute_branch_is_wen_yu(eps, u):
    """Wen & Yu: the drag on a sphere in a suspension is that on the isolated sphere at
    the superficial velocity U = eps u, times eps^-3.65 (Re = 2 to 5,300: the
    Schiller-Naumann and Newton branches of the isolated sphere)."""
    isolated = force("gidaspow", eps * u, 1.0)
    assert force("gidaspow", u, eps) == pytest.approx(isolated * eps ** -3.65, rel=1e-12)


def test_gidaspow_isolated_sphere_is_schiller_naumann():
    """C_d = 24/Re (1 + 0.15 Re^0.687): 27.6 at Re = 1; Stokes' 24/Re as Re -> 0 (at
    Re = 1e-6 the correction is 0.15 Re^0.687 = 1.1e-5, measured: bound 1e-4); Newton's 0.44 at
    and above Re = 1000, the matching point Schiller and Naumann give."""
    assert drag_coefficient("gidaspow", 1.0) == pytest.approx(27.6, rel=1e-12)
    assert drag_coefficient("gidaspow", 1e-6) * 1e-6 == pytest.approx(24.0, rel=1e-4)
    for re in (1000.0, 5e3, 1e5):
        assert drag_coefficient("gidaspow", re) == pytest.approx(0.44, rel=1e-12)


# Beetstra

def test_beetstra_isolated_sphere_at_low_re_is_stokes():
    """eps = 1, Re = 2.7e-6: the inertial term is 0.413 Re / 24 x 8.4 Re^-0.343 /
    Re^-1/2 = 5e-8 of Stokes' 3 pi eta d u (measured 5.1e-8): bound 1e-6."""
    u = 1e-8
    assert force("beetstra", u, 1.0) == pytest.approx(3 * math.pi * ETA * D * u, rel=1e-6)


@pytest.mark.parametrize("eps", [0.4, 0.45])
def test_beetstra_dense_bed_at_low_re_is_carman_kozeny(eps):
    """Re ~ 1e-6 in a bed of void 0.4 and 0.45: -dp/dy = 180 eta (1 - eps)^2 U /
    (eps^3 d^2) (Carman-Kozeny), which Beetstra's first term 10 phi / eps^2 is; its
    second, eps^2 (1 + 1.5 sqrt(phi)), adds 0.92 % and 1.6 % (computed from the
    published form): the bed's drag must exceed Carman-Kozeny by 0.5-2.5 %."""
    u = 1e-6
    ck = 180 * ETA * (1 - eps) ** 2 * (eps * u) / (eps ** 3 * D ** 2)
    assert 1.005 < bed_gradient("beetstra", eps, u) / ck < 1.025


@pytest.mark.parametrize("re", [1.0, 10.0])
def test_beetstra_isolated_sphere_follows_the_standard_drag_curve(re):
    """eps = 1, Re = 1 and 10: within 10 % of Schiller-Naumann's standard drag curve
    (Beetstra's fit to lattice-Boltzmann arrays, measured: 6.0 % and 5.8 % below it)."""
    standard = 24 / re * (1 + 0.15 * re ** 0.687)
    assert drag_coefficient("beetstra", re) == pytest.approx(standard, rel=0.10)


# All laws

@pytest.mark.parametrize("law", ["di_felice", "gidaspow", "beetstra"])
def test_drag_is_along_the_slip_and_isotropic(law):
    """The drag acts along the slip velocity, with a magnitude that does not depend on
    its direction (round-off: 1e-12), and vanishes with it."""
    slip = np.array([0.3, -1.1, 0.7])
    f = fine_drag(law, slip, 0.6, D, RHO, ETA)
    scale = np.linalg.norm(f) * np.linalg.norm(slip)
    assert np.allclose(np.cross(f, slip), 0.0, atol=1e-12 * scale)
    assert f @ slip > 0
    assert np.linalg.norm(f) == pytest.approx(force(law, np.linalg.norm(slip), 0.6), rel=1e-12)
    assert fine_drag(law, np.zeros(3), 0.6, D, RHO, ETA).tolist() == [0.0, 0.0, 0.0]
