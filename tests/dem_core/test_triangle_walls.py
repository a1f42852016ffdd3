"""Triangle-surface walls behave like the plane they tessellate, also at seams.

Reference: an infinite plane wall with the same contact law. A sphere landing exactly
on a shared edge or a shared vertex must feel one contact (not two or six), so its
rebound equals the plane's; a sphere rolling with friction across many triangles
keeps its tangential spring from triangle to triangle, so its motion equals the
plane's. Both to 1e-9 relative (round-off of different but equivalent geometry).
"""

import numpy as np
import pytest

from conftest import DENSITY, RADIUS, make_sim
from dem_core import TriangleSurface


def grid_surface(n: int, size: float = 0.04) -> TriangleSurface:
    """The square [-size/2, size/2]^2 of the plane y = 0 as 2 n^2 triangles."""
    s = np.linspace(-size / 2, size / 2, n + 1)
    vx, vz = np.meshgrid(s, s, indexing="ij")
    verts = np.column_stack([vx.ravel(), np.zeros(vx.size), vz.ravel()])
    idx = lambda i, j: i * (n + 1) + j  # noqa: E731
    tris = []
    for i in range(n):
        for j in range(n):
            tris += [[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)],
                     [idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]]
    return TriangleSurface(verts, tris)


def drop(wall, x0, v0, friction=0.0, duration=0.01, gravity=(0, 0, 0)):
    sim = make_sim(restitution=0.5, friction=friction, gravity=gravity)
    if wall == "plane":
        sim.add_plane((0, 0, 0), (0, 1, 0))
    else:
        sim.add_surface(wall)
    sim.add_particles([x0], RADIUS, DENSITY, [v0])
    peak = 0

    def watch(s):
        nonlocal peak
        peak = max(peak, s.n_contacts)

    sim.run(duration, watch, every=1)
    return sim, peak


@pytest.mark.parametrize("where", ["edge", "vertex", "face"])
def test_impact_on_a_seam_equals_plane(where):
    surf = grid_surface(2)  # vertex at the origin, diagonal edges through it
    x0 = {"edge": [0.005, RADIUS + 1e-5, 0.005], "vertex": [0.0, RADIUS + 1e-5, 0.0],
          "face": [0.012, RADIUS + 1e-5, 0.004]}[where]
    ref, _ = drop("plane", x0, [0, -0.5, 0])
    got, peak = drop(surf, x0, [0, -0.5, 0])
    assert peak == 1
    assert np.allclose(got.velocities, ref.velocities, rtol=1e-9, atol=1e-12)


def test_rolling_across_triangles_equals_plane():
    surf = grid_surface(16)  # 2.5 mm cells: the sphere crosses many seams
    x0 = [-0.015, RADIUS - 1e-7, -0.011]
    v0 = [1.0, 0.0, 0.7]
    kw = dict(friction=0.3, duration=0.03, gravity=(0, -9.81, 0))
    ref, _ = drop("plane", x0, v0, **kw)
    got, peak = drop(surf, x0, v0, **kw)
    assert peak == 1
    assert np.allclose(got.positions, ref.positions, rtol=1e-9, atol=1e-12)
    assert np.allclose(got.angular_velocities, ref.angular_velocities, rtol=1e-9, atol=1e-9)
    assert abs(ref.angular_velocities[0]).max() > 10  # it did roll
