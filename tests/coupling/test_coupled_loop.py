"""The coupled loop (coupling.loop) on a small bed of 3 mm spheres falling into a
box of gas with a weak upflow.

References: (1) the two clocks agree: gas time = DEM time = steps x n_c x dt_DEM
(1e-12 relative; measured 1.3e-13, the sum of 20 gas steps); (2) after every
coupled step the gas's drag equals minus the particles' drag, each particle's
K_p (u(x_p) - v_p) at the solved gas velocity, to 1e-10 relative to the sum of the
drag magnitudes (the exchange's exact balance, coupling.exchange, through the loop's
deposits and solves; measured 4e-15), for the equal-order and the Taylor-Hood gas;
(3) the default gas step is DEFAULT_GAS_DT to within one DEM step.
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


def test_bad_coupling_settings_are_refused():
    sim, gas = small_bed()
    with pytest.raises(ValueError, match="gas_dt"):
        CoupledSimulation(sim, gas, gas_dt=-1e-3)
