"""Mesh convergence on a manufactured solution with eps varying in 0.5-0.9 and a
non-zero, varying drag (fem_gas.manufactured), on four gmsh meshes of the unit cube.

Theory (smooth solution, Taylor-Hood P2/P1, Q2/Q1): u L2 order 3, u H1 order 2, p L2
order 2; checked on the last mesh pair within 0.15. That is the spread of the orders
measured: the tetrahedral meshes are unstructured, so their orders vary from pair to
pair (u H1: 1.24, 2.06, 1.89; last pairs measured: u L2 2.99 hex, 3.01 tet, u H1
2.00, 1.89). The pressure may converge faster than its theoretical order on these
meshes (superconvergence: 2.33 on hexahedra, 2.84 on tetrahedra), so for p only the
lower side is checked.
Stabilised equal order (P1/P1, Q1/Q1, PSPG/SUPG): u H1 order 1 within 0.15
(measured 1.03 hex, 1.06 tet). Its velocity L2 order is 1.8-1.9 here, not 2 (checked
above 1.5): the residual of linear elements lacks most of the viscous term, which
PSPG turns into an O(tau) error where eps varies (it vanishes for eps = 1: a Stokes
variant of this problem gives 1.99). Its pressure converges at 1.45-1.50 (checked
above 0.85). The slow tier repeats both on finer meshes.
"""

import pytest

from fem_gas.manufactured import manufactured_study


def study(discretisation, hexahedra, sizes):
    result = manufactured_study(discretisation, hexahedra, sizes, log=lambda line: None)
    print("\n" + result.table())
    return result


@pytest.mark.parametrize("hexahedra", [True, pytest.param(False, marks=pytest.mark.slow)],
                         ids=["hex", "tet"])
def test_taylor_hood_orders(hexahedra):
    r = study("taylor-hood", hexahedra, (2, 4, 6, 8))
    assert r.orders("u L2")[-1] == pytest.approx(3.0, abs=0.15)
    assert r.orders("u H1")[-1] == pytest.approx(2.0, abs=0.15)
    assert r.orders("p L2")[-1] >= 2.0 - 0.15


@pytest.mark.parametrize("hexahedra", [True, pytest.param(False, marks=pytest.mark.slow)],
                         ids=["hex", "tet"])
def test_equal_order_orders(hexahedra):
    r = study("equal-order", hexahedra, (4, 8, 12, 16))
    assert r.orders("u H1")[-1] == pytest.approx(1.0, abs=0.15)
    assert r.orders("u L2")[-1] > 1.5
    assert r.orders("p L2")[-1] > 1.0 - 0.15


@pytest.mark.slow
@pytest.mark.parametrize("hexahedra, sizes, tol", [(True, (12, 16), 0.05), (False, (10, 12), 0.1)],
                         ids=["hex", "tet"])
def test_taylor_hood_orders_on_finer_meshes(hexahedra, sizes, tol):
    """Slow tier: the asymptotic orders on finer meshes (113k and 40k unknowns), with
    tighter bounds: measured u L2 3.00 and 3.02, u H1 2.00 and 2.04, p L2 2.04 and
    2.24 (the pressure's superconvergence fades). Hexahedra are structured (0.05);
    the unstructured tetrahedra's orders still vary from pair to pair by about 0.15
    (3.34 then 3.02 for u L2 on sizes 8-10-12), so 0.1 for them."""
    r = study("taylor-hood", hexahedra, sizes)
    assert r.orders("u L2")[-1] == pytest.approx(3.0, abs=tol)
    assert r.orders("u H1")[-1] == pytest.approx(2.0, abs=tol)
    assert r.orders("p L2")[-1] >= 2.0 - tol


@pytest.mark.slow
@pytest.mark.parametrize("hexahedra", [True, False], ids=["hex", "tet"])
def test_equal_order_orders_on_finer_meshes(hexahedra):
    """Slow tier: sizes 16 and 24 (63k and 49k unknowns). Measured u H1 1.03 and 1.04
    (checked 1 +- 0.05), u L2 1.87 and 1.96 (checked above 1.8: closer to 2 than on
    the coarse meshes, as the O(tau) error of the stabilisation shrinks), p L2 1.65 and
    1.69 (checked above 1.5)."""
    r = study("equal-order", hexahedra, (16, 24))
    assert r.orders("u H1")[-1] == pytest.approx(1.0, abs=0.05)
    assert r.orders("u L2")[-1] > 1.8
    assert r.orders("p L2")[-1] > 1.5
