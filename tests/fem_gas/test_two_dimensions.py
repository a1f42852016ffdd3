"""The gas solver on 2D meshes (a surface in the plane z = 0, y up; docs/guide/gas_solver.md).

References, exact: plane Poiseuille flow between walls x = 0 and x = W, u_y = 6 U x (W -
x) / W^2 (mean U), dp/dy = -12 eta U / W^2 + rho g_y, with the profile given at both
ends (a do-nothing outlet's zero traction would not hold it: its shear eta du_y/dx is
not zero); plug flow through a uniform bed, dp/dy = -beta U / eps^2 + rho g_y. g is
the 2D default (0, -9.81), so each pressure gradient also checks it.
"""

import numpy as np
import pytest

from fem_gas import GasProperties, GasSolver, Inlet, Velocity, box_mesh
from fem_gas.measures import point_probe

W, H, U, ETA, RHO = 0.02, 0.06, 0.05, 1e-3, 1.2
POISEUILLE_GRADIENT = -12 * ETA * U / W ** 2 - RHO * 9.81


def profile(x):
    return np.vstack([0.0 * x[0], 6 * U * x[0] * (W - x[0]) / W ** 2])


def channel(n: int, discretisation: str, quadrilaterals: bool = True) -> GasSolver:
    gm = box_mesh(size=(W, H), cells=(n, 3 * n), hexahedra=quadrilaterals)
    s = GasSolver(gm, GasProperties(RHO, ETA),
                  {"inlet": Velocity(profile), "outlet": Velocity(profile), "walls": "wall"},
                  discretisation=discretisation)
    s.solve_steady()
    return s


def errors(s: GasSolver) -> tuple[float, float]:
    """(largest nodal velocity error / peak velocity, relative pressure-gradient error)."""
    X = s.V.tabulate_dof_coordinates()
    u = s.u.x.array.reshape(-1, 2)
    exact = profile(X.T)[1]
    du = max(np.abs(u[:, 1] - exact).max(), np.abs(u[:, 0]).max()) / (1.5 * U)
    slope = np.polyfit(s.Q.tabulate_dof_coordinates()[:, 1], s.p.x.array, 1)[0]
    return du, abs(slope / POISEUILLE_GRADIENT - 1)


@pytest.mark.parametrize("quadrilaterals", [True, False], ids=["quad", "tri"])
def test_taylor_hood_poiseuille_is_exact(quadrilaterals):
    """P2/Q2 velocities hold the parabola and P1/Q1 pressures the linear p: only
    round-off remains (measured 2e-14 on quadrilaterals); checked at 1e-9. The probe
    reads the centre line's 1.5 U."""
    s = channel(4, "taylor-hood", quadrilaterals)
    du, dp = errors(s)
    assert du < 1e-9 and dp < 1e-9
    u, _ = point_probe(s, [(W / 2, H / 2)])()
    assert u.shape == (1, 2)
    assert u[0, 1] == pytest.approx(1.5 * U, rel=1e-9)


def test_equal_order_poiseuille_converges():
    """Q1/Q1 cannot hold the parabola: the velocity error falls at second order (measured
    0.117 -> 0.031 from 4 to 8 cells across, order 1.93; checked >= 1.8), the pressure
    gradient within 2 % at 8 cells (measured 0.5 %)."""
    (du4, _), (du8, dp8) = errors(channel(4, "equal-order")), errors(channel(8, "equal-order"))
    assert np.log2(du4 / du8) >= 1.8
    assert dp8 < 0.02


@pytest.mark.parametrize("discretisation", ["equal-order", "taylor-hood"])
def test_uniform_bed_plug_flow_2d(discretisation):
    """Plug flow through a uniform bed on triangles: exact for both (round-off, checked
    at 1e-6 of the gradient and 1e-9 m/s)."""
    eps, beta = 0.4, 2000.0
    gm = box_mesh(size=(0.1, 0.3), cells=(3, 9), hexahedra=False)
    s = GasSolver(gm, GasProperties(1.2, 1.8e-5),
                  {"inlet": Inlet((0, 0.4)), "outlet": "outlet", "walls": "slip"},
                  discretisation=discretisation)
    s.set_fields(eps=eps, beta=beta)
    s.solve_steady()
    slope = np.polyfit(s.Q.tabulate_dof_coordinates()[:, 1], s.p.x.array, 1)[0]
    assert slope == pytest.approx(-beta * 0.4 / eps ** 2 - 1.2 * 9.81, rel=1e-6)
    assert np.allclose(s.u.x.array.reshape(-1, 2), (0, 0.4 / eps), atol=1e-9)


def test_2d_input_is_checked():
    """Vectors with the wrong number of components are refused when the solver is
    built, naming the mesh's dimension."""
    gm = box_mesh(size=(0.1, 0.3), cells=(2, 6))
    conditions = {"inlet": "inlet", "outlet": "outlet", "walls": "wall"}
    with pytest.raises(ValueError, match="gas mesh is 2D: give 2"):
        GasSolver(gm, GasProperties(gravity=(0, -9.81, 0)), conditions)
    with pytest.raises(ValueError, match="2D mesh must have 2 components"):
        GasSolver(gm, None, conditions | {"inlet": Inlet((0, 1, 0))})
    assert GasSolver(gm, None, conditions).dim == 2  # the default inlet: 1 m/s along +y


def test_a_surface_off_the_plane_is_refused():
    import gmsh

    from fem_gas.mesh_io import gmsh_session, mesh_from_gmsh_model

    with gmsh_session():
        gmsh.model.add("tilted")
        s = gmsh.model.occ.addRectangle(0, 0, 0, 1, 1)
        gmsh.model.occ.rotate([(2, s)], 0, 0, 0, 1, 0, 0, 0.3)
        gmsh.model.occ.synchronize()
        edges = [t for _, t in gmsh.model.getBoundary([(2, s)], oriented=False)]
        gmsh.model.addPhysicalGroup(1, edges, name="walls")
        gmsh.model.addPhysicalGroup(2, [s], name="gas")
        gmsh.model.mesh.generate(2)
        with pytest.raises(ValueError, match="must lie in the plane z = 0"):
            mesh_from_gmsh_model()


def test_particles_need_a_3d_gas():
    from coupling import CoupledSimulation
    from dem_core import ContactLaw, Simulation

    gas = GasSolver(box_mesh(size=(0.1, 0.3), cells=(2, 6)), None,
                    {"inlet": "inlet", "outlet": "outlet", "walls": "wall"})
    with pytest.raises(ValueError, match="gas mesh is 2D but the particles move in 3D"):
        CoupledSimulation(Simulation(ContactLaw()), gas)
