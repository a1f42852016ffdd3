"""Helmholtz-smoothed deposition (coupling.smoothing).

References: (1) conservation: the filter's rows sum to the lumped mass, so the
smoothed field holds the deposited volume to the CG tolerance (1e-12 relative);
(2) boundedness, the discrete maximum principle of an M-matrix: 0 <= phi_smooth <=
max phi_centroid on hexahedra. The box's tetrahedra are not all non-obtuse (a few
stiffness entries off the diagonal are positive, 1e-6 against -4e-6), so there the
lower bound holds to 1e-6 of the maximum (measured -1.4e-7); (3) the transfer
function of two passes of (1 - L^2 / 2 lap): a Neumann mode cos(pi y / H) comes out
scaled by 1 / (1 + (pi L / H)^2 / 2)^2, up to an O(h^2) discretisation error (this
grid: 60 cells, checked at 1e-4).
"""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest

from coupling import ParticleLocator
from coupling.operators import FieldOperators
from coupling.smoothing import HelmholtzFilter
from fem_gas import box_mesh

SIZE = np.array([0.102, 0.306, 0.102])


@pytest.mark.parametrize("hexahedra", [True, False], ids=["hex", "tet"])
def test_smoothing_conserves_and_stays_bounded(hexahedra):
    gm = box_mesh(cells=(5, 15, 5), hexahedra=hexahedra)
    loc = ParticleLocator(gm)
    rng = np.random.default_rng(11)
    x = rng.uniform(0.001, 0.999, (3000, 3)) * SIZE * np.array([1, 0.5, 1])  # lower half
    r = rng.uniform(0.001, 0.002, len(x))
    cells = loc.initial_cells(x)
    centroid = FieldOperators(loc).solid_fraction(x, r, cells).x.array
    smooth_ops = FieldOperators(loc, filter_length=0.01)
    smooth = smooth_ops.solid_fraction(x, r, cells).x.array
    volume = np.sum(4 / 3 * np.pi * r ** 3)
    assert np.sum(smooth * smooth_ops.nodal_volume) == pytest.approx(volume, rel=1e-12)
    assert smooth.min() >= (-1e-6 * smooth.max() if not hexahedra else -1e-14)
    assert smooth.max() <= centroid.max()
    assert np.std(smooth[smooth > 0.01]) < np.std(centroid[centroid > 0.01])


def test_filter_damps_a_mode_as_the_continuous_operator():
    gm = box_mesh(cells=(4, 60, 4))
    ops = FieldOperators(ParticleLocator(gm))
    y = ops.P1.tabulate_dof_coordinates()[:, 1]
    H, L = SIZE[1], 0.02
    mode = np.cos(np.pi * y / H)
    out = HelmholtzFilter(ops.P1, L).apply(ops.nodal_volume * mode)
    gain = np.dot(out, mode) / np.dot(mode, mode)
    assert gain == pytest.approx(1 / (1 + (np.pi * L / H) ** 2 / 2) ** 2, rel=1e-4)


def test_bad_filter_length_is_refused():
    gm = box_mesh(cells=(2, 2, 2))
    with pytest.raises(ValueError, match="filter_length"):
        FieldOperators(ParticleLocator(gm), filter_length=0.0)
