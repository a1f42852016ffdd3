"""The coupled loop (coupling.loop) on a small bed of 3 mm spheres falling into a
box of gas with a weak upflow.

References: (1) the two clocks agree: gas time = DEM time = steps x n_c x dt_DEM
(1e-12 relative; measured 1.3e-13, the sum of 20 gas steps); (2) after every
coupled step the gas's drag equals minus the particles' drag, each particle's
K_p (u(x_p) - v_p) at the solved gas velocity, to 1e-10 relative to the sum of the
drag magnitudes (the exchange's exact balance, coupling.exchange, through the loop's
deposits and solves; measured 4e-15), for the equal-order and the Taylor-Hood gas;
(3) the default gas step is DEFAULT_GAS_DT to within one DEM step; (4) with the rows
sorted in space at every gas step (dem_core.spatial_order) the run is the unsorted
one: the exchange follows the rows, so only the order of sums changes (positions by
id within 1e-12 m, pressure within 1e-9 relative; measured 7e-18 m and 1e-14;
leaving the exchange's cells unsorted moves them by 1.5e-8 m and 7e-9).
"""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest

from coupling import CoupledSimulation
from coupling.policy import DEFAULT_GAS_DT
from tests.support.beds import small_bed


@pytest.mark.parametrize("discretisation", ["equal-order", "taylor-hood"])
def test_loop_keeps_clocks_and_momentum_balance(discretisation):
    sim, gas = small_bed(discretisation)
    run = CoupledSimulation(sim, gas)
    assert abs(run.gas_dt - DEFAULT_GAS_DT) <= sim.dt
    for _ in range(20):
        run.step()
        on_gas, on_particles = run.exchange.drag_on_gas(), run.exchange.drag_on_particles()
        scale = np.abs(run.exchange.drag_coefficient[:, None]
                       * (sim.gas_velocity - sim.velocities)).sum()
        assert np.abs(on_gas + on_particles).max() <= 1e-10 * scale
    assert gas.time == pytest.approx(sim.time, rel=1e-12)
    assert sim.time == pytest.approx(20 * run.coupling_interval * sim.dt, rel=1e-12)
    assert sim.velocities[:, 1].min() < -0.05  # the particles did fall: real drag
    assert np.all(np.isfinite(gas.u.x.array))


def test_rows_sorted_at_every_gas_step_change_nothing():
    runs = []
    for sort in (False, True):
        sim, gas = small_bed()
        run = CoupledSimulation(sim, gas)
        sim.sort_every = run.coupling_interval if sort else 0
        run.step(10)
        runs.append((sim.positions[np.argsort(sim.ids)], gas.p.x.array.copy()))
    (x0, p0), (x1, p1) = runs
    assert np.abs(x1 - x0).max() <= 1e-12
    assert np.abs(p1 - p0).max() <= 1e-9 * np.abs(p0).max()


def test_bad_coupling_settings_are_refused():
    sim, gas = small_bed()
    with pytest.raises(ValueError, match="gas_dt"):
        CoupledSimulation(sim, gas, gas_dt=-1e-3)
