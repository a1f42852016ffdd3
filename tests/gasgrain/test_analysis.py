"""The study's figures of merit on synthetic runs with known answers.

Reference: Ergun (Eq. 33), the lift-off line (Eq. 34) and the bed's momentum balance
themselves. Packed runs whose bed drop is exactly Ergun's, one fluidised run exactly
on the lift-off line and one lid-bound run (the lid carries half the bed's weight,
the gas 1.5x it): the measured lift-off must be the Ergun/Eq. 34 intersection (1e-9)
and the plateau error zero, while every lifted run's plateau is +25 % (the mean of 0
and +50 %). A decelerating bed: the gas carries 0.9 of the weight while the centre
of mass slows by 0.1 g, so the balance closes with the inertia term and misses by
10 % without it.
"""


import pytest

from gasgrain.analysis import analyse_case, inertia_share
from gasgrain.correlations import G, ergun_gradient, ergun_liftoff_velocity, liftoff_gradient
from gasgrain.cases import Case
from gasgrain.fluidised_bed import RunResult
from gasgrain.scene import load
from tests.support.demos import SCENE

D, VOID = 0.006, 0.4


def run(u, gradient, expansion, walls, rise=(0.0, 0.0)):
    return RunResult("c", u, [0.0, 1.0], [gradient] * 2, [gradient] * 2, [expansion] * 2,
                     [walls] * 2, [0, 0], [0.0, 0.0], 1.0, {"particle_steps": 1}, 100,
                     list(rise))


def analyse(runs):
    return analyse_case(Case(D, D), {"n": 100, "bed": 0.62, "bulk": 1 - VOID}, runs,
                        load(SCENE))


def test_liftoff_of_the_fluidised_runs_is_the_ergun_eq34_intersection():
    line = liftoff_gradient(VOID, 1000.0, 1.2)
    ergun = {u: ergun_gradient(VOID, u, D, 1.2, 1.8e-5) for u in (0.3, 0.6)}
    runs = [run(u, e, 0.0, e / line - 1.0) for u, e in ergun.items()]  # the floor: the rest
    runs += [run(1.6, line, 0.2, 0.0), run(2.0, 1.5 * line, 0.5, 0.5)]
    r = analyse(runs)
    assert r["regime"] == ["packed", "packed", "fluidised", "held by the lid"]
    assert r["fluidised_inflows"] == [1.6]
    assert r["plateau_error"] == pytest.approx(0.0, abs=1e-12)
    assert r["plateau_error_all_lifted"] == pytest.approx(0.25, rel=1e-12)
    exact = ergun_liftoff_velocity(VOID, D, 1000.0, 1.2, 1.8e-5)
    assert r["liftoff_measured"] == pytest.approx(exact, rel=1e-9)
    assert r["liftoff_measured_all_lifted"] > 1.05 * exact  # the lid-bound run lifts it
    assert r["momentum_balance_error"] == pytest.approx([0.0] * 4, abs=1e-12)


def test_momentum_balance_counts_the_beds_deceleration():
    line = liftoff_gradient(VOID, 1000.0, 1.2)
    slowing = run(1.6, 0.9 * line, 0.2, 0.0, rise=(0.3, 0.3 - 0.1 * G))  # over 1 s
    assert inertia_share(slowing) == pytest.approx(-0.1, rel=1e-12)
    r = analyse([run(0.3, ergun_gradient(VOID, 0.3, D, 1.2, 1.8e-5), 0.0, -0.9), slowing])
    assert r["momentum_balance_error"][1] == pytest.approx(0.0, abs=1e-12)
    assert r["momentum_balance_error"][0] == pytest.approx(
        ergun_gradient(VOID, 0.3, D, 1.2, 1.8e-5) / line - 0.1, rel=1e-9)
    no_rise = run(1.6, 0.9 * line, 0.2, 0.0, rise=())  # a record without rise velocities
    assert inertia_share(no_rise) is None
