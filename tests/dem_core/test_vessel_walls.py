"""A vessel mesh's tagged wall facets as a DEM container: a sphere rolling and sliding
across the facets of a cylinder wall gains no energy.

Reference: energy. The cylinder bed of meshes.cylinder (R = 5 cm, facets of ~1 cm,
780 triangles on its side) is lying down (gravity along -x), so its curved wall is
the floor; a 6 mm sphere starts at the bottom moving 0.6 m/s round the
circumference and swings back and forth to +-52 degrees, across ~9 facets per pass.
(1) Elastic and frictionless (e = 1, mu = 0): nothing may dissipate, so the
mechanical energy (kinetic + potential + springs) stays within 1 % of the kinetic
energy over 0.5 s (measured: 0.04 %; Verlet's own error at t_c/20 is ~0.3 % of the
spring energy) — a contact doubled at a facet seam, or a normal that jumps as the
sphere crosses one, would kick it far beyond that.
(2) With friction and damping (e = 0.5, mu = 0.5) it only falls, by 9.7e-6 J of its
3.1e-5 J over 0.5 s, sampled every 250 steps; velocity Verlet's energy is not exactly
monotone once the damping has all but stopped the sphere (measured: rises of up to
2.9e-13 J between samples), so a sample may rise by at most 1e-9 |E_0| + 1e-12 J.
"""

import numpy as np
import pytest

from dem_core import ContactLaw, Simulation, TriangleSurface
from fem_gas.mesh_io import gmsh_session
from meshes import cylinder_bed

R, r = 0.05, 0.003


@pytest.fixture(scope="module")
def wall(tmp_path_factory):
    path = tmp_path_factory.mktemp("vessel") / "cylinder.msh"
    with gmsh_session():
        cylinder_bed(radius=R, height=0.1, h=0.01, path=path)
    return TriangleSurface.from_file(path, groups=["walls"])


def swing(wall, restitution, friction):
    sim = Simulation(ContactLaw(stiffness=1e4, restitution=restitution, friction=friction),
                     gravity=(-9.81, 0, 0))
    sim.add_surface(wall)
    # 1 mm above the circle: clear of the facets (inscribed, up to 0.26 mm inside it)
    sim.add_particles([[-(R - r - 0.001), 0.05, 0.0]], r, 1000.0, [[0.0, 0.0, 0.6]])
    energy = lambda: sim.kinetic_energy() + sim.potential_energy() + sim.contact_energy()  # noqa: E731
    e0, trace, angles = energy(), [], []
    for _ in range(200):
        sim.step(250)
        trace.append(energy())
        angles.append(np.degrees(np.arctan2(sim.positions[0, 2], -sim.positions[0, 0])))
    return sim, e0, np.array(trace), np.array(angles)


def test_walls_come_from_the_tagged_facets_only(wall):
    assert len(wall.triangles) > 400
    assert np.allclose(np.hypot(wall.vertices[np.unique(wall.triangles), 0],
                                wall.vertices[np.unique(wall.triangles), 2]), R, rtol=1e-9)


def test_elastic_sphere_crossing_facets_keeps_its_energy(wall):
    sim, e0, trace, angles = swing(wall, 1.0, 0.0)
    ke0 = 0.5 * sim.masses[0] * 0.36
    assert np.abs(trace - e0).max() < 0.01 * ke0
    assert angles.max() > 40 and angles.min() < -40  # it swung both ways, across facets


def test_damped_rolling_sphere_only_loses_energy(wall):
    sim, e0, trace, _ = swing(wall, 0.5, 0.5)
    assert np.all(np.diff(np.concatenate([[e0], trace])) <= 1e-9 * abs(e0) + 1e-12)
