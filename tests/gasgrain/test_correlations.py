"""Packed-bed correlations against values worked by hand (void 0.4, U = 1 m/s,
d = 6 mm, Table 1's gas and particles), and the lift-off definition of
gasgrain.analysis on synthetic data where the answer is known.

The hand values are exact decimals (1e-12: round-off), except Wen & Yu's minimum
fluidisation velocity, worked to 5 digits (1.3321 m/s: rounding up to 3.8e-5,
measured 2.9e-5; bound 1e-4). The synthetic runs' answers are exact (1e-12), the
lift-off found by a 200-step bisection (1e-9)."""

import math
from types import SimpleNamespace

import pytest

from gasgrain.analysis import analyse_case
from gasgrain.correlations import (ergun_gradient, ergun_liftoff_velocity, liftoff_gradient,
                                   wen_yu_velocity)
from gasgrain.cases import Case
from gasgrain.scene import load
from tests.support.demos import SCENE

RHO_G, ETA, RHO_P, D = 1.2, 1.8e-5, 1000.0, 0.006


def test_hand_values():
    # 150 eta 0.36 / (0.064 d^2) = 421.875 ; 1.75 rho_g 0.6 / (0.064 d) = 3281.25
    assert ergun_gradient(0.4, 1.0, D, RHO_G, ETA) == pytest.approx(3703.125, rel=1e-12)
    assert liftoff_gradient(0.4, RHO_P, RHO_G) == pytest.approx(0.6 * 998.8 * 9.81, rel=1e-12)
    # Ar = 7.8386e6, Re_mf = 532.8
    assert wen_yu_velocity(D, RHO_P, RHO_G, ETA) == pytest.approx(1.3321, rel=1e-4)
    u = ergun_liftoff_velocity(0.4, D, RHO_P, RHO_G, ETA)
    assert ergun_gradient(0.4, u, D, RHO_G, ETA) == pytest.approx(
        liftoff_gradient(0.4, RHO_P, RHO_G), rel=1e-12)


def test_liftoff_definition_on_synthetic_runs():
    """Packed runs (no expansion) at 1.1 x Ergun, fluidised ones (expanded 5 %, the
    walls carrying 1 % of the weight) at 0.95 x the lift-off line: the measured
    lift-off is where 1.1 x Ergun reaches 0.95 x the line."""
    scene = load(SCENE)
    void, case = 0.4, Case(D, D)
    line = liftoff_gradient(void, RHO_P, RHO_G)
    runs = []
    for u in (0.4, 0.8, 1.2, 1.6, 2.0):
        g = 1.1 * ergun_gradient(void, u, D, RHO_G, ETA)
        lifted = g > 0.95 * line
        runs.append(SimpleNamespace(inflow=u, mean=0.95 * line if lifted else g,
                                    band_mean=0.9 * line if lifted else g, std=0.0, band_std=0.0,
                                    expansion=[0.05 if lifted else 0.0],
                                    wall_load=[0.01 if lifted else 0.0], wall_s=1.0,
                                    times=[0.0], rise_velocity=[0.0],
                                    timing={"particle_steps": 1}))
    row = analyse_case(case, {"n": 1, "bed": 0.6, "bulk": 1 - void}, runs, scene)
    lo, hi = 0.1, 3.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if 1.1 * ergun_gradient(void, mid, D, RHO_G, ETA) < 0.95 * line else (lo, mid)
    assert row["liftoff_measured"] == pytest.approx(0.5 * (lo + hi), rel=1e-9)
    lifted = [r.inflow for r in runs if r.expansion[0] > 0]
    assert row["liftoff_bracket"] == [max(r.inflow for r in runs if r.inflow not in lifted),
                                      min(lifted)]
    assert row["ergun_error_prelift"] == pytest.approx(0.1, rel=1e-12)
    assert row["plateau_error"] == pytest.approx(-0.05, rel=1e-12)
    assert row["regime"][-1] == "fluidised"
    assert row["momentum_balance_error"][-1] == pytest.approx(-0.06, rel=1e-12)
    assert math.isclose(row["liftoff_ergun_eq34"], ergun_liftoff_velocity(void, D, RHO_P, RHO_G, ETA))
