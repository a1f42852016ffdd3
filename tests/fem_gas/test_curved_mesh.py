"""The gas solver on second-order (curved) gmsh meshes, both discretisations.

A cylinder of radius R = 10 mm and length L = 60 mm meshed by gmsh with tetrahedra of
~4 mm, whose mid-edge nodes lie on the true wall (gmsh.model.mesh.setOrder(2)), and
the same mesh with straight cells.

* Plug flow through a uniform bed with free-slip walls: u = U/eps along the axis is
  tangent to the true wall, so it and the pressure gradient -beta U/eps^2 + rho g_y
  are exact there. On the mesh the wall's normals tilt off the axis, by O(h) on the
  straight cells' flat facets and O(h^2) on the curved ones: the gradient's error was
  measured 9.5e-5 (equal order) and 1.8e-5 (Taylor-Hood) on the curved mesh,
  converging at order ~4 (2.2e-5 / 5.4e-6 at 2.8 mm), against 5.4e-3 and 5.6e-3 on
  the straight one. Bound: 5e-4 on the curved mesh, and the straight one at least 10x
  worse.
* Hagen-Poiseuille flow, eps = 1, no-slip walls, the parabolic profile of mean U given
  at the inlet: the pressure gradient 8 eta U / R^2, fitted in the middle third (the
  traction-free outlet of the symmetric-stress form does not hold Poiseuille's shear
  there, which moves the end-to-end drop by ~3 %). Taylor-Hood on the curved mesh
  measured -2.7e-4 (-1.1e-4 at 2.8 mm), bound 1e-3; on the straight mesh +4.0 % (the
  duct's polygonal section). Equal order, whose linear velocity cannot hold the
  parabola on 2.5 cells per radius, measured -22 % at 4 mm and -12 % at 2.8 mm: bound
  30 %, and the finer mesh closer.
"""

import numpy as np
import pytest
import ufl
from dolfinx import fem

from fem_gas import GasProperties, GasSolver, Inlet, Velocity, Wall
from fem_gas.mesh_io import gmsh_session, mesh_from_gmsh_model

ETA, RHO, EPS, U, BETA = 1.8e-5, 1.2, 0.4, 0.4, 2.0e4
R, L, H = 0.01, 0.06, 0.004


def cylinder(order: int, h: float = H):
    import gmsh

    from meshes.cylinder import cylinder_bed
    with gmsh_session():
        cylinder_bed(radius=R, height=L, h=h)
        gmsh.model.mesh.setOrder(order)
        return mesh_from_gmsh_model()


def axial_slope(s, lo: float = 0.0, hi: float = L) -> float:
    """Least-squares dp/dy over the pressure nodes with lo < y < hi."""
    X = s.Q.tabulate_dof_coordinates()
    inside = (X[:, 1] > lo) & (X[:, 1] < hi)
    return np.polyfit(X[inside, 1], s.p.x.array[inside], 1)[0]


def test_the_mesh_is_curved():
    """The second-order mesh holds the cylinder's volume far closer than the straight
    one (whose wall is a polygon inside the circle)."""
    exact = np.pi * R ** 2 * L
    volume = {order: fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=cylinder(order).mesh)))
              for order in (1, 2)}
    assert cylinder(2).mesh.geometry.cmap.degree == 2
    assert abs(volume[2] / exact - 1) < 0.1 * abs(volume[1] / exact - 1)


def plug_flow_error(order: int, discretisation: str) -> float:
    s = GasSolver(cylinder(order), GasProperties(RHO, ETA),
                  {"inlet": Inlet((0, U, 0)), "outlet": "outlet", "walls": "slip"},
                  discretisation=discretisation)
    s.set_fields(eps=EPS, beta=BETA)
    s.solve_steady()
    return axial_slope(s) / (-BETA * U / EPS ** 2 - RHO * 9.81) - 1.0


@pytest.mark.parametrize("discretisation", ["equal-order", "taylor-hood"])
def test_plug_flow_on_a_curved_mesh(discretisation):
    curved = plug_flow_error(2, discretisation)
    assert abs(curved) < 5e-4
    assert abs(plug_flow_error(1, discretisation)) > 10 * abs(curved)


def poiseuille_error(order: int, discretisation: str, h: float = H) -> float:
    mean = 0.01
    profile = lambda x: np.vstack([0 * x[0], 2 * mean * (1 - (x[0] ** 2 + x[2] ** 2) / R ** 2),  # noqa: E731
                                   0 * x[0]])
    s = GasSolver(cylinder(order, h), GasProperties(RHO, ETA, (0, 0, 0)),
                  {"inlet": Velocity(profile), "outlet": "outlet", "walls": Wall()},
                  discretisation=discretisation, convection=False)
    s.set_fields(eps=1.0, beta=0.0)
    s.solve_steady()
    return -axial_slope(s, L / 3, 2 * L / 3) / (8 * ETA * mean / R ** 2) - 1.0


def test_poiseuille_on_a_curved_mesh():
    assert abs(poiseuille_error(2, "taylor-hood")) < 1e-3
    assert abs(poiseuille_error(1, "taylor-hood")) > 1e-2
    coarse, fine = (poiseuille_error(2, "equal-order", h) for h in (H, 0.7 * H))
    assert abs(coarse) < 0.3 and abs(fine) < abs(coarse)
