"""A steady state does not depend on the time step that reached it.

Equal order's stabilisation tracks its velocity subscale in time (fem_gas.forms), so
that at a steady state the subscale is -tau_s R whatever dt; time stepping then
converges to the steady solve's (u, p). The flow: a frozen bed (eps = 0.45, beta =
2000 kg/m^3/s) filling the lower half of a column, its top a jump of eps inside the
column, below a freeboard, no-slip walls imposed weakly, a gas 100x as viscous as
air (Re ~ 10, so that Picard's steady solve converges and the flow settles in
~0.4 s). Q1 cannot represent this flow, so the strong residual and hence the
stabilisation are far from zero: a subscale computed with dt inside tau (the
quasi-static choice) ends 19 % (dt = 10 ms) and 54 % (2 ms) of the peak velocity
away from the steady solve. Stepping stops once a step changes u by less than 1e-11
of its peak; with LU solves (the default) what remains was measured at 3e-11 (u)
and 6e-13 (p), checked at 1e-8.
"""

import numpy as np
import pytest

from fem_gas import GasProperties, GasSolver, Inlet, box_mesh

ETA, RHO, BED_TOP = 2e-3, 1.2, 0.06


@pytest.fixture(scope="module")
def column():
    return box_mesh(size=(0.04, 0.12, 0.04), cells=(4, 12, 4))


def frozen_bed(gm) -> GasSolver:
    s = GasSolver(gm, GasProperties(RHO, ETA), {"inlet": Inlet((0, 0.2, 0)),
                                                 "outlet": "outlet", "walls": "wall"})
    s.set_fields(eps=lambda x: np.where(x[1] < BED_TOP, 0.45, 1.0),
                 beta=lambda x: np.where(x[1] < BED_TOP, 2000.0, 0.0))
    return s


def stepped_to_steady(gm, dt: float) -> GasSolver:
    s = frozen_bed(gm)
    previous = s.u.x.array.copy()
    for _ in range(1000):
        s.step(dt)
        change = np.abs(s.u.x.array - previous).max()
        previous = s.u.x.array.copy()
        if change < 1e-11 * np.abs(previous).max():
            return s
    raise AssertionError(f"no steady state after 1000 steps of {dt} s")


@pytest.mark.parametrize("dt", [0.01, 0.002])
def test_time_stepping_reaches_the_steady_solve(column, dt):
    steady = frozen_bed(column)
    steady.solve_steady()
    stepped = stepped_to_steady(column, dt)
    peak = np.abs(steady.u.x.array).max()
    freeboard = steady.V.tabulate_dof_coordinates()[:, 1] > BED_TOP + 0.02
    core = np.abs(steady.u.x.array.reshape(-1, 3)[freeboard]).max()
    assert core > 1.05 * 0.2  # walls slow the gas: the freeboard's core is faster than U
    assert np.abs(stepped.u.x.array - steady.u.x.array).max() < 1e-8 * peak
    assert np.abs(stepped.p.x.array - steady.p.x.array).max() < 1e-8 * np.ptp(steady.p.x.array)
