"""Conservation of the particle-gas exchange, serial and on 2 MPI ranks.

References (both from the partition of unity of the P1 shape functions and deposits
built on the drag term's own measure, fem_gas.forms.drag_measure, see
coupling.exchange; every bound is round-off, with margin for summation orders):
  * deposited solid volume = total particle volume, 1e-12 relative (centroid and
    Helmholtz-smoothed deposition; measured 9e-16);
  * drag on the gas + drag on the particles = 0, 1e-10 relative to the sum of the
    drag magnitudes, with the particles' drag as the DEM's drag law computes it
    (measured 4e-15 at most; the net force is 0.72 of that sum, so a real force is
    balanced);
  * 2 ranks give the serial totals (the same particles, split by owned cells;
    measured 1e-14, bound 1e-10);
  * the same with Taylor-Hood, whose quadratic velocity the particles see as its
    nodal averages (the drag integrated by the cells' quadrature, not at vertices);
  * smoothed (coupling.smoothing), the solid fraction, the drag and the velocity the
    particles see go through the same filter, whose adjoint property keeps every one
    of these balances (the filter's CG solves at 1e-13 relative).
"""

import numpy as np
import pytest

from tests.support.processes import CASES

CASE = CASES / "exchange_case.py"


def check_balance(r):
    assert r["clamped"] == 0
    assert r["deposited_volume"] == pytest.approx(r["particle_volume"], rel=1e-12)
    dem, on_p, on_gas = (np.array(r[k]) for k in ("dem_drag", "drag_on_particles", "drag_on_gas"))
    assert np.abs(on_p - dem).max() <= 1e-10 * r["drag_scale"]
    assert np.abs(on_gas + dem).max() <= 1e-10 * r["drag_scale"]
    assert np.abs(dem).max() > 1e-3 * r["drag_scale"]  # a real net force is balanced


@pytest.mark.parametrize("mesh", ["hex", "tet"])
@pytest.mark.parametrize("smoothing", [[], ["0.01"]], ids=["centroid", "smoothed"])
def test_exchange_conserves_serial_and_two_ranks(run_case, mesh, smoothing):
    serial, parallel = run_case(CASE, 1, mesh, *smoothing), run_case(CASE, 2, mesh, *smoothing)
    assert parallel["ranks"] == 2 and parallel["n"] == serial["n"] == 4000
    for r in (serial, parallel):
        check_balance(r)
    for key in ("deposited_volume", "dem_drag", "drag_on_gas"):
        assert np.allclose(parallel[key], serial[key], rtol=1e-10, atol=0), key


@pytest.mark.parametrize("mesh", ["hex", "tet"])
@pytest.mark.parametrize("smoothing", [[], ["0.01"]], ids=["centroid", "smoothed"])
def test_taylor_hood_exchange_conserves(run_case, mesh, smoothing):
    serial, parallel = (run_case(CASE, n, mesh, "taylor-hood", *smoothing) for n in (1, 2))
    for r in (serial, parallel):
        check_balance(r)
    for key in ("dem_drag", "drag_on_gas"):
        assert np.allclose(parallel[key], serial[key], rtol=1e-10, atol=0), key
