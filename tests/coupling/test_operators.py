"""Particle <-> field operators: conservation and exactness.

References: the shape functions partition unity, so deposition conserves totals to
round-off (volume: 1e-12 relative, measured 2e-16; forces: the gas receives exactly
minus what the particles feel, 1e-10 relative to the sum of their magnitudes,
measured 7e-18); P1 interpolation and gradients are exact for linear fields (1e-12
and 1e-10, measured 4e-15 and 3e-14: a gradient divides by the cell size).
"""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest
from dolfinx import fem

from coupling import ParticleLocator
from coupling.operators import MAX_SOLID_FRACTION, FieldOperators
from fem_gas import box_mesh

SIZE = np.array([0.102, 0.306, 0.102])


def setup(hexahedra, n=5000, seed=3):
    gm = box_mesh(cells=(5, 15, 5), hexahedra=hexahedra)
    loc = ParticleLocator(gm)
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.001, 0.999, (n, 3)) * SIZE
    return gm, loc, FieldOperators(loc), x, loc.initial_cells(x), rng


@pytest.mark.parametrize("hexahedra", [True, False], ids=["hex", "tet"])
def test_deposition_conserves_volume_and_force(hexahedra):
    gm, loc, ops, x, cells, rng = setup(hexahedra)
    r = rng.uniform(0.001, 0.002, len(x))
    phi = ops.solid_fraction(x, r, cells)
    volume = 4 / 3 * np.pi * r ** 3
    deposited = np.sum(phi.x.array * ops.nodal_volume)
    assert ops.clamped_nodes == 0
    assert deposited == pytest.approx(volume.sum(), rel=1e-12)
    drag = rng.normal(0, 1e-3, (len(x), 3))
    on_gas = -ops.deposit(x, cells, drag)
    assert np.abs(on_gas.sum(axis=0) + drag.sum(axis=0)).max() <= 1e-10 * np.abs(drag).sum()


@pytest.mark.parametrize("hexahedra", [True, False], ids=["hex", "tet"])
def test_interpolation_exact_for_linear_fields(hexahedra):
    gm, loc, ops, x, cells, _ = setup(hexahedra)
    a, b = np.array([2.0, -1.0, 0.5]), 0.3
    f = fem.Function(ops.P1)
    f.interpolate(lambda p: b + a @ p)
    assert np.allclose(ops.interpolate(f, x, cells), b + x @ a, rtol=1e-12, atol=1e-12)
    assert np.allclose(ops.gradient(f, x, cells), a, rtol=1e-10, atol=1e-10)


def test_dense_packing_is_clamped_and_counted():
    gm, loc, ops, x, cells, _ = setup(True, n=20000)
    phi = ops.solid_fraction(x, np.full(len(x), 0.004), cells)
    assert ops.clamped_nodes > 0
    assert phi.x.array.max() == MAX_SOLID_FRACTION


def test_particles_outside_are_refused():
    gm, loc, ops, x, cells, _ = setup(True, n=10)
    cells[3] = -1
    with pytest.raises(ValueError, match="no gas cell"):
        ops.deposit(x, cells, np.ones(10))
