"""The small DEM scenes of tests/dem_core: one sphere size, one contact law."""

import numpy as np

from dem_core import ContactLaw, Simulation, TriangleSurface

#: the test sphere: radius [m], density [kg/m^3], mass [kg]
RADIUS, DENSITY = 0.003, 1000.0
MASS = DENSITY * 4.0 / 3.0 * np.pi * RADIUS ** 3


def make_sim(restitution=0.5, friction=0.0, gravity=(0.0, 0.0, 0.0), dt=None,
             overlap_limit=0.25, rotation=True, **kw) -> Simulation:
    """A simulation with k_n = 1e4 N/m and no walls; `kw` goes to ContactLaw."""
    return Simulation(ContactLaw(stiffness=1.0e4, restitution=restitution, friction=friction, **kw),
                      gravity=gravity, dt=dt, overlap_limit=overlap_limit, rotation=rotation)


def grid_surface(n: int, size: float = 0.04) -> TriangleSurface:
    """The square [-size/2, size/2]^2 of the plane y = 0 as 2 n^2 triangles."""
    s = np.linspace(-size / 2, size / 2, n + 1)
    vx, vz = np.meshgrid(s, s, indexing="ij")
    verts = np.column_stack([vx.ravel(), np.zeros(vx.size), vz.ravel()])
    tris = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = (i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1,
                          i * (n + 1) + j + 1)
            tris += [[a, b, c], [a, c, d]]
    return TriangleSurface(verts, tris)
