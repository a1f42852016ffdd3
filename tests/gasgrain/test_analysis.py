"""The study's figures of merit on synthetic runs with known answers.

Reference: Ergun (Eq. 33) and the lift-off line (Eq. 34) themselves. Packed runs whose
bed drop is exactly Ergun's, one wall-free fluidised run exactly on the lift-off line
and one lid-bound run (the lid carries half the bed's weight, the gas 1.5x it): the
wall-free lift-off must be the Ergun/Eq. 34 intersection (1e-9) and the wall-free
plateau error zero, while the all-runs plateau is +25 % (the mean of 0 and +50 %).
"""

from pathlib import Path

import pytest

from gasgrain.analysis import analyse_case
from gasgrain.correlations import ergun_gradient, ergun_liftoff_velocity, liftoff_gradient
from gasgrain.fluidised_bed import Case, RunResult
from gasgrain.scene import load

D, VOID = 0.006, 0.4


def run(u, gradient, expansion, walls):
    return RunResult("c", u, [0.0], [gradient], [gradient], [expansion], [walls], [0], [0.0],
                     1.0, {"particle_steps": 1}, 100)


def test_wall_free_liftoff_is_the_ergun_eq34_intersection():
    scene = load(Path(__file__).resolve().parents[2] / "demos" / "scenes" / "fluidised_bed.toml")
    line = liftoff_gradient(VOID, 1000.0, 1.2)
    runs = [run(u, ergun_gradient(VOID, u, D, 1.2, 1.8e-5), 0.0, -0.5) for u in (0.3, 0.6)]
    runs += [run(1.6, line, 0.2, 0.01), run(2.0, 1.5 * line, 0.5, 0.5)]
    r = analyse_case(Case(D, D), {"n": 100, "bed": 0.62, "bulk": 1 - VOID}, runs, scene)
    assert r["wall_free_inflows"] == [1.6]
    assert r["plateau_error_wall_free"] == pytest.approx(0.0, abs=1e-12)
    assert r["plateau_error"] == pytest.approx(0.25, rel=1e-12)
    exact = ergun_liftoff_velocity(VOID, D, 1000.0, 1.2, 1.8e-5)
    assert r["liftoff_measured_wall_free"] == pytest.approx(exact, rel=1e-9)
    assert r["liftoff_measured"] > 1.05 * exact  # the lid-bound run lifts it
