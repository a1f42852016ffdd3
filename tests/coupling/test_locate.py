"""Particle location in gas meshes: the C++ tracker against dolfinx's own search.

Reference: dolfinx's compute_colliding_cells (exact geometry). Points on a facet
belong to several cells; there we only require ours to be among dolfinx's. The
tracker walks only for the points that left their cell's neighbourhood: 17 (hex)
and 18 (tet) of the 3,000, the 20 moved far among them (measured; checked 1-199).
"""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest
from dolfinx import geometry

from coupling import ParticleLocator
from fem_gas import box_mesh

SIZE = np.array([0.102, 0.306, 0.102])


def dolfinx_cells(gm, pts):
    mesh = gm.mesh
    tree = geometry.bb_tree(mesh, 3)
    col = geometry.compute_colliding_cells(mesh, geometry.compute_collisions_points(tree, pts), pts)
    return [set(col.links(i)) for i in range(len(pts))]


@pytest.mark.parametrize("hexahedra", [True, False], ids=["hex", "tet"])
def test_tracking_agrees_with_dolfinx(hexahedra):
    gm = box_mesh(cells=(5, 15, 5), hexahedra=hexahedra)
    loc = ParticleLocator(gm)
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, (3000, 3)) * SIZE
    cells = loc.initial_cells(x)
    assert (cells >= 0).all()
    # move every point a little (a coupling step) and a few far (a walk)
    x2 = x + rng.normal(0, 0.002, x.shape)
    x2[:20] = rng.uniform(0, 1, (20, 3)) * SIZE
    x2 = np.clip(x2, 1e-9, SIZE - 1e-9)
    walks = loc.track(x2, cells)
    assert 0 < walks < 200
    ref = dolfinx_cells(gm, x2)
    assert all(c in r for c, r in zip(cells, ref))


def test_points_outside_get_minus_one():
    gm = box_mesh(cells=(3, 9, 3))
    loc = ParticleLocator(gm)
    x = np.array([[0.05, 0.1, 0.05], [0.05, 0.4, 0.05], [-0.01, 0.1, 0.05]])
    cells = np.zeros(3, dtype=np.int64)
    loc.track(x, cells)
    assert cells[0] >= 0 and cells[1] == -1 and cells[2] == -1


def test_bad_cells_array_is_refused():
    loc = ParticleLocator(box_mesh(cells=(2, 6, 2)))
    with pytest.raises(ValueError, match="int64"):
        loc.track(np.zeros((2, 3)), np.zeros(2, dtype=np.int32))
