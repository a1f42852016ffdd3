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
components vanish by symmetry (measured up to 2.4e-3 of the drag, equal order at
3.3 mm, on these unstructured meshes; bound 5e-3).
"""

import pytest

from tests.support.demos import load_demo

#: demos/sphere_drag.py: the mesh, the solve and the reference
DEMO = load_demo("sphere_drag")


@pytest.mark.parametrize("discretisation, bound", [("taylor-hood", 0.015), ("equal-order", 0.03)])
def test_stokes_drag_of_a_sphere_in_a_spherical_container(discretisation, bound):
    r = DEMO.solve(0.003, discretisation)
    assert r["drag_N"] > 0  # it resists the motion
    assert abs(r["error"]) < bound
    assert r["cross_stream"] < 5e-3
    assert r["balance"] < 1e-6
