"""The force of the gas on a boundary (fem_gas.measures.boundary_force), from the
discrete momentum residual, against Stokes drag with a wall correction.

Reference: a sphere of radius a translating at U at the centre of a fixed concentric
spherical container of radius b, in creeping flow: the drag is
F = 6 pi eta a U K(lambda), lambda = a/b, with the exact wall factor
K = (1 - lambda^5) / (1 - 9/4 lambda + 5/2 lambda^3 - 9/4 lambda^5 + lambda^6)
(Cunningham 1910, Williams 1915; Happel & Brenner, Low Reynolds Number
Hydrodynamics, 1965). lambda = 0.5: K = 7.29. The shell between the spheres is
meshed by gmsh with second-order (curved) tetrahedra, h ~ 3 mm for a = 10 mm.

Measured: Taylor-Hood +0.52 % (+1.2 % at h = 4 mm: order ~3), equal order +1.1 %
(-4.6 % at 4 mm, +1.1 % at 2 mm: its O(tau) stabilisation error). Bounds 1.5 % and
3 %. The force on the container is minus that on the sphere (the gas's momentum
balance: no body force, no inertia) to the solver's tolerance, and the cross-stream
components vanish by symmetry (measured up to 1.8e-3 of the drag, equal order at 4 mm;
bound 3e-3).
"""

import numpy as np
import pytest

from fem_gas import GasProperties, GasSolver, Velocity
from fem_gas.measures import boundary_force
from fem_gas.mesh_io import gmsh_session, mesh_from_gmsh_model

A, B, U, ETA = 0.01, 0.02, 1e-3, 1.8e-5


def wall_factor(lam: float) -> float:
    return (1 - lam ** 5) / (1 - 2.25 * lam + 2.5 * lam ** 3 - 2.25 * lam ** 5 + lam ** 6)


def spherical_shell(h: float):
    """The gas between a sphere of radius A ('sphere') and one of radius B
    ('container'), both centred at the origin; curved tetrahedra of size ~h."""
    import gmsh

    with gmsh_session():
        gmsh.model.add("shell")
        shell, _ = gmsh.model.occ.cut([(3, gmsh.model.occ.addSphere(0, 0, 0, B))],
                                      [(3, gmsh.model.occ.addSphere(0, 0, 0, A))])
        gmsh.model.occ.synchronize()
        groups = {"sphere": [], "container": []}
        for dim, tag in gmsh.model.getBoundary(shell, oriented=False):
            x0, _, _, x1, _, _ = gmsh.model.getBoundingBox(dim, tag)
            groups["sphere" if x1 - x0 < A + B else "container"].append(tag)
        for name, tags in groups.items():
            gmsh.model.addPhysicalGroup(2, tags, name=name)
        gmsh.model.addPhysicalGroup(3, [shell[0][1]], name="gas")
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.setOrder(2)
        return mesh_from_gmsh_model()


@pytest.mark.parametrize("discretisation, bound", [("taylor-hood", 0.015), ("equal-order", 0.03)])
def test_stokes_drag_of_a_sphere_in_a_spherical_container(discretisation, bound):
    s = GasSolver(spherical_shell(0.003), GasProperties(1.2, ETA, (0, 0, 0)),
                  {"sphere": Velocity((0, U, 0)), "container": Velocity((0, 0, 0))},
                  discretisation=discretisation, convection=False)
    s.set_fields(eps=1.0, beta=0.0)
    s.solve_steady()
    on_sphere, on_container = boundary_force(s, "sphere")(), boundary_force(s, "container")()
    drag = 6 * np.pi * ETA * A * U * wall_factor(A / B)
    assert on_sphere[1] / -drag - 1 == pytest.approx(0, abs=bound)  # it resists the motion
    assert np.abs(on_sphere[[0, 2]]).max() < 3e-3 * drag
    assert np.allclose(on_container, -on_sphere, rtol=0, atol=1e-6 * drag)
