"""Triangle-surface walls behave like the plane they tessellate, also at seams.

Reference: an infinite plane wall with the same contact law. A sphere landing exactly
on a shared edge or a shared vertex must feel one contact (not two or six), so its
rebound equals the plane's; a sphere rolling with friction across many triangles
keeps its tangential spring from triangle to triangle, so its motion equals the
plane's. Both to round-off of different but equivalent geometry: measured 4e-16 m/s
on the rebound velocities, 3e-15 relative on the rolling positions and 3e-13 rad/s
on spins of over 10 rad/s; bounds 1e-9 relative (1e-12 m/s, 1e-12 m, 1e-9 rad/s
absolute near zero).
"""

import numpy as np
import pytest

from tests.support.dem import DENSITY, RADIUS, grid_surface, make_sim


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
