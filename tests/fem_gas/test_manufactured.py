"""Mesh convergence on a manufactured solution with eps varying in 0.5-0.9 and a
non-zero, varying drag (fem_gas.manufactured), on four gmsh meshes of the unit cube.

Theory (smooth solution, Taylor-Hood P2/P1, Q2/Q1): u L2 order 3, u H1 order 2, p L2
order 2; checked on the last mesh pair within 0.15. The pressure may converge faster
than its theoretical order on these meshes (superconvergence: 2.4 on hexahedra, 2.9
on tetrahedra here), so for p only the lower side is checked.
Stabilised equal order (P1/P1, Q1/Q1, PSPG/SUPG): u H1 order 1 (within 0.15). Its
velocity L2 order is 1.7 here, not 2: the residual of linear elements lacks most of
the viscous term, which PSPG turns into an O(tau) error where eps varies (it vanishes
for eps = 1: a Stokes variant of this problem gives 1.99); recorded in the README.
"""

import pytest

from fem_gas.manufactured import manufactured_study


def study(discretisation, hexahedra, sizes):
    result = manufactured_study(discretisation, hexahedra, sizes, log=lambda line: None)
    print("\n" + result.table())
    return result


@pytest.mark.parametrize("hexahedra", [True, False], ids=["hex", "tet"])
def test_taylor_hood_orders(hexahedra):
    r = study("taylor-hood", hexahedra, (2, 4, 6, 8))
    assert r.orders("u L2")[-1] == pytest.approx(3.0, abs=0.15)
    assert r.orders("u H1")[-1] == pytest.approx(2.0, abs=0.15)
    assert r.orders("p L2")[-1] >= 2.0 - 0.15


@pytest.mark.parametrize("hexahedra", [True, False], ids=["hex", "tet"])
def test_equal_order_orders(hexahedra):
    r = study("equal-order", hexahedra, (4, 8, 12, 16))
    assert r.orders("u H1")[-1] == pytest.approx(1.0, abs=0.15)
    assert r.orders("u L2")[-1] > 1.5
    assert r.orders("p L2")[-1] > 1.0 - 0.15
