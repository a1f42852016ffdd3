"""The parts of a bed scene's run, each against an independent answer: the vessel's
inside and wall clearance against the cylinder's analytic shape, the outward normals
of its flat groups, the size distributions against their moments, and a triangle
wall switched off (an orifice opening)."""

import math

import numpy as np
import pytest

from dem_core import ContactLaw, Simulation, TriangleSurface
from gasgrain.bed.geometry import VesselGeometry
from gasgrain.bed.model import Species
from gasgrain.bed.probes import lacey_index
from gasgrain.bed.sizes import diameters, draw, mean_particle_mass
from gasgrain.scene_schema import SceneError

R, H, CELL = 0.03, 0.1, 0.01


@pytest.fixture(scope="module")
def cylinder(tmp_path_factory) -> VesselGeometry:
    from meshes import cylinder_bed
    from meshes.tagging import gmsh_session

    path = tmp_path_factory.mktemp("vessel") / "cylinder.msh"
    with gmsh_session():
        cylinder_bed(radius=R, height=H, h=CELL, path=path)
    return VesselGeometry(path)


def test_inside_the_vessel(cylinder):
    """Points inside the meshed cylinder: the mesh's facets are chords of the circle,
    so every point a chord's sagitta (h^2 / 8R, 0.42 mm) inside the circle is in it,
    and every point outside the circle is not."""
    x = np.random.default_rng(1).uniform([-1.2 * R, -0.1 * H, -1.2 * R],
                                         [1.2 * R, 1.1 * H, 1.2 * R], (20000, 3))
    rho = np.hypot(x[:, 0], x[:, 2])
    sag = CELL ** 2 / (8 * R) * 1.5  # (1.5: facets up to ~1.2 h long)
    surely_in = (rho < R - sag) & (x[:, 1] > 1e-9) & (x[:, 1] < H - 1e-9)
    surely_out = (rho > R) | (x[:, 1] < 0) | (x[:, 1] > H)
    inside = cylinder.contains(x)
    assert inside[surely_in].all()
    assert not inside[surely_out].any()


def test_clear_of_the_walls(cylinder):
    """A sphere of radius r is clear of the side wall where rho < R - sag - r, and
    touches it beyond R - r (the sampling may refuse up to a quarter radius more)."""
    r = 0.002
    x = np.column_stack([np.linspace(0, R, 400), np.full(400, 0.5 * H), np.zeros(400)])
    clear = cylinder.clear_of(["walls"], x, r)
    sag = CELL ** 2 / (8 * R) * 1.5
    assert clear[x[:, 0] < R - sag - 1.25 * r - 1e-4].all()
    assert not clear[x[:, 0] > R - r].any()


def test_the_volume_below_a_height(cylinder):
    """fill.height's V(h), integrated by points drawn in the tetrahedra: the meshed
    cylinder's section is the same at every height, so V(h) = V(H) h / H to the
    sampling's error (16 points in each of its 1,496 cells: measured within 0.21 %; the
    draw is seeded), and V(H) is the inscribed polygon's prism, below pi R^2 H by
    under 2.5 % for edges of R / 3 (measured 1.4 %)."""
    from gasgrain.bed.fill_height import VolumeBelow

    volume = VolumeBelow(cylinder, np.array([0.0, 1.0, 0.0]))
    whole = volume(H)
    assert 0.975 < whole / (np.pi * R ** 2 * H) < 1.0
    for h in (0.25 * H, 0.5 * H, 0.8 * H):
        assert volume(h) / whole == pytest.approx(h / H, rel=5e-3)
        assert volume.height_of(volume(h)) == pytest.approx(h, rel=5e-3)
    assert volume(-0.01) == 0.0 and volume.bottom == pytest.approx(0.0, abs=1e-12)


def _file_fill(tmp_path, cylinder, name: str, text: str, species=("beads",)):
    """The particles a file fill reads from `text` saved as `name`, in the cylinder."""
    import tomllib

    from gasgrain.bed.fill import initial_particles
    from gasgrain.scene import load
    from tests.gasgrain.test_bed_scene import SCENES, write

    (tmp_path / name).write_text(text)
    raw = tomllib.loads((SCENES / "silo.toml").read_text())
    raw["species"] = [{"name": n, "diameter": 0.004, "density": 1000.0} for n in species]
    raw["fill"] = {"method": "file", "file": name}
    return initial_particles(load(write(tmp_path, raw)), cylinder)


def test_a_bed_from_a_csv_or_a_vtp(tmp_path, cylinder):
    """A file fill reads what was written: a CSV with species names, the .vtp a run
    writes (species as indices), and a binary .vtp with radii (uncompressed, 64-bit
    header: as ParaView saves one), to the digits written."""
    import base64

    from gasgrain.snapshots import write_vtp

    x = np.array([[0.0, 0.01, 0.0], [0.01, 0.02, -0.005], [-0.01, 0.05, 0.01]])
    d = np.array([0.004, 0.003, 0.0035])
    rows = "".join(f"{a},{b},{c},{e},{n}\n" for (a, b, c), e, n in zip(x, d, "aba"))
    p = _file_fill(tmp_path, cylinder, "bed.csv", "x,y,z,diameter,species\n" + rows, "ab")
    assert np.array_equal(p.x, x) and np.array_equal(p.d, d) and p.species.tolist() == [0, 1, 0]
    write_vtp(tmp_path / "bed.vtp", x, {"diameter": d, "species": [1, 0, 1]})
    p = _file_fill(tmp_path, cylinder, "run.vtp", (tmp_path / "bed.vtp").read_text(), "ab")
    assert np.array_equal(p.x, x) and np.array_equal(p.d, d) and p.species.tolist() == [1, 0, 1]

    def binary(values, kind):
        raw = np.asarray(values, kind).tobytes()
        return base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode()

    text = ('<VTKFile type="PolyData" header_type="UInt64"><PolyData><Piece NumberOfPoints="3">'
            f'<Points><DataArray type="Float32" NumberOfComponents="3" format="binary">'
            f'{binary(x.ravel(), "<f4")}</DataArray></Points><PointData>'
            f'<DataArray type="Float64" Name="radius" format="binary">{binary(d / 2, "<f8")}'
            f'</DataArray></PointData></Piece></PolyData></VTKFile>')
    p = _file_fill(tmp_path, cylinder, "saved.vtp", text)
    assert np.allclose(p.x, x, rtol=1e-7) and np.array_equal(p.d, d)
    assert p.species.tolist() == [0, 0, 0]


@pytest.mark.parametrize("name, text, words", [
    ("bed.vtp", "<VTKFile><PolyData><Piece NumberOfPoints='1'><Points><DataArray "
     "format='ascii'>0 0.01 0</DataArray></Points></Piece></PolyData></VTKFile>",
     ["needs its points and a point array 'diameter' or 'radius'"]),
    ("bed.vtp", "<VTKFile compressor='vtkZLibDataCompressor'><PolyData><Piece/></PolyData>"
     "</VTKFile>", ["compressed data", "Compressor Type: None"]),
    ("bed.vtp", "<VTKFile><PolyData><Piece NumberOfPoints='1'><Points><DataArray "
     "format='appended' offset='0'/></Points><PointData><DataArray Name='diameter' "
     "format='ascii'>0.004</DataArray></PointData></Piece></PolyData></VTKFile>",
     ["stored 'appended'", "Data Mode: Ascii or Binary"]),
    ("bed.vtp", "<VTKFile><PolyData><Piece NumberOfPoints='1'><Points><DataArray "
     "format='ascii'>0 0.01 0</DataArray></Points><PointData><DataArray Name='diameter' "
     "format='ascii'>0.004</DataArray><DataArray Name='species' format='ascii'>3"
     "</DataArray></PointData></Piece></PolyData></VTKFile>", ["species ['3']", "0 to 0"]),
    ("bed.vtp", "<VTKFile><PolyData>", ["not a VTK XML file"]),
    ("bed.csv", "x,y,z,diameter\n0,0.01,0,-0.004\n", ["diameters > 0"]),
    ("bed.csv", "x,y,z,diameter\n0,0.01\n", ["fill.file"]),
    ("bed.csv", "x,y,z,diameter\n0,0.5,0,0.004\n", ["1 centres lie outside the vessel"]),
    ("bed.csv", "x,y,z,diameter,species\n0,0.01,0,0.004,sand\n", ["species ['sand']"]),
], ids=["no-sizes", "compressed", "appended", "species-index", "xml", "size", "short",
        "outside", "species-name"])
def test_a_bad_particle_file_is_refused(tmp_path, cylinder, name, text, words):
    with pytest.raises(SceneError) as err:
        _file_fill(tmp_path, cylinder, name, text)
    message = str(err.value)
    assert "\n" not in message and "fill.file" in message, message
    for w in words:
        assert w in message, message


def test_a_parabolic_inlet_keeps_the_mean_velocity(cylinder):
    """inlet_profile over the cylinder's inlet (the base, y = 0), as quadratic elements
    see it: the factor's mean over the inlet's triangles is 1 (each triangle's edge
    midpoints: exact for a quadratic; checked here by 4,000 points drawn uniformly over
    the triangles, whose mean has a standard error of 0.009: measured 0.9945), it is 0
    at the rim and, as Poiseuille's profile in a round pipe, twice the mean on the
    axis (to the inscribed polygon's shape: measured 1.965). For linear elements the
    mean of its linear interpolant is 1: the vertex rule, to round-off."""
    from gasgrain.bed.gas import inlet_profile

    linear = inlet_profile(cylinder, "inlet", 1)
    tris = cylinder.points[cylinder.groups["inlet"]]
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]),
                                axis=1)
    at_vertices = linear(tris.reshape(-1, 3).T).reshape(-1, 3).mean(axis=1)
    assert (area * at_vertices).sum() / area.sum() == pytest.approx(1.0, rel=1e-12)
    f = inlet_profile(cylinder, "inlet", 2)
    rng = np.random.default_rng(3)
    pick = rng.choice(len(tris), 4000, p=area / area.sum())
    w = rng.dirichlet(np.ones(3), 4000)
    x = np.einsum("nk,nkd->nd", w, tris[pick])
    assert f(x.T).mean() == pytest.approx(1.0, abs=0.02)
    assert f(np.array([[0.0], [0.0], [0.0]]))[0] == pytest.approx(2.0, rel=0.03)
    assert f(np.array([[R], [0.0], [0.0]]))[0] == pytest.approx(0.0, abs=1e-9)


def test_flat_groups_face_outward(cylinder):
    centre, normal, area = cylinder.plane("inlet")
    assert np.allclose(normal, [0, -1, 0]) and abs(centre[1]) < 1e-12
    assert area == pytest.approx(math.pi * R ** 2, rel=0.03)  # a polygon in the circle
    assert np.allclose(cylinder.plane("outlet")[1], [0, 1, 0])
    with pytest.raises(SceneError, match="'walls' is not flat"):
        cylinder.plane("walls")


def species(**kw) -> Species:
    return Species(name="s", **kw)


def test_normal_sizes_by_number():
    """Mean and deviation of a normal distribution truncated at 3 sigma: the mean
    unchanged, the deviation 0.9865 sigma (the truncated normal's), to sampling error."""
    d = draw(species(distribution="normal", diameter=0.004, std=0.0004), 100_000,
             np.random.default_rng(0))
    assert d.min() >= 0.004 - 3 * 0.0004 and d.max() <= 0.004 + 3 * 0.0004
    assert d.mean() == pytest.approx(0.004, abs=4 * 0.0004 / math.sqrt(1e5))
    assert d.std() == pytest.approx(0.9865 * 0.0004, rel=0.01)


def test_lognormal_median_and_spread():
    d = draw(species(distribution="lognormal", diameter=0.002, sigma=0.3), 100_000,
             np.random.default_rng(0))
    assert np.median(d) == pytest.approx(0.002, rel=0.01)
    assert np.log(d).std() == pytest.approx(0.9865 * 0.3, rel=0.01)


def test_a_sieve_table_gives_its_mass_fractions():
    """Classes drawn by number so that their masses come out in the table's ratios."""
    table = [[0.002, 0.2], [0.003, 0.5], [0.004, 0.3]]
    d = draw(species(distribution="table", sizes=table), 200_000, np.random.default_rng(0))
    mass = np.array([(d[d == size] ** 3).sum() for size, _ in table])
    assert mass / mass.sum() == pytest.approx([w for _, w in table], abs=0.01)


def test_a_mass_gives_that_mass():
    s = species(distribution="uniform", min_diameter=0.003, max_diameter=0.005, mass=0.05)
    d = diameters(s, 2500.0, np.random.default_rng(0))
    total = (2500.0 * math.pi / 6 * d ** 3).sum()
    assert abs(total - 0.05) <= 2500.0 * math.pi / 6 * 0.005 ** 3  # within one particle
    # the mean mass of a uniform distribution of d: rho pi/6 (b^4 - a^4) / (4 (b - a))
    exact = 2500.0 * math.pi / 6 * (0.005 ** 4 - 0.003 ** 4) / (4 * 0.002)
    assert mean_particle_mass(s, 2500.0) == pytest.approx(exact, rel=0.01)


def test_a_wall_switched_off_lets_the_sphere_fall():
    """A sphere resting on a triangle falls freely once the triangle is switched off:
    after 0.1 s it has fallen g t^2 / 2 = 49 mm (the first step's contact aside)."""
    tri = TriangleSurface([[-1, 0, -1], [1, 0, -1], [0, 0, 2]], [[0, 1, 2]])
    sim = Simulation(ContactLaw(stiffness=1e4, restitution=0.5, friction=0.0))
    k = sim.add_surface(tri)
    sim.add_particles([[0.0, 0.002, 0.0]], 0.002, 1000.0)
    sim.run(0.2)
    assert sim.positions[0, 1] == pytest.approx(0.002, abs=1e-4)  # resting on it
    sim.set_surface_active(k, False)
    y0, t0 = sim.positions[0, 1], sim.time
    sim.run(0.1)
    fall = y0 - sim.positions[0, 1]
    assert fall == pytest.approx(0.5 * 9.81 * (sim.time - t0) ** 2, rel=0.01)
    with pytest.raises(ValueError, match="no triangle wall 3"):
        sim.set_surface_active(3, False)


def test_lacey_index_of_a_random_and_a_segregated_bed():
    """Lacey's index is 1 for a random mixture (the cells' variance is then the
    binomial p(1 - p)/n: its sampling error over 512 cells of ~20 particles is 6 % of
    it, 0.006 of the index) and 0 for species A below, B above an interface along the
    cells' faces (every cell holds one species: S = S0 up to p's sampling error)."""
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 1.0, (10000, 3))
    random_a = rng.uniform(size=len(x)) < 0.3
    assert lacey_index(x, random_a, cell=0.125) == pytest.approx(1.0, abs=0.02)
    below = x[:, 1] < 0.5
    assert abs(lacey_index(x, below, cell=0.125)) < 0.02
    assert math.isnan(lacey_index(x, np.zeros(len(x), bool), cell=0.1))


def test_a_hexahedral_box(tmp_path):
    """A box of hexahedra (quadrilateral faces): inside exactly where 0 < x < size,
    its groups as triangles covering each face's area, its faces' normals outward."""
    from meshes import box_bed
    from meshes.tagging import gmsh_session

    size = (0.06, 0.2, 0.03)
    with gmsh_session():
        box_bed(size, (6, 20, 3), path=tmp_path / "box.msh")
    box = VesselGeometry(tmp_path / "box.msh")
    x = np.random.default_rng(2).uniform(-0.01, 0.21, (20000, 3))
    inside = np.all((x > 1e-9) & (x < np.array(size) - 1e-9), axis=1)
    outside = np.any((x < 0) | (x > np.array(size)), axis=1)
    found = box.contains(x)
    assert found[inside].all() and not found[outside].any()
    centre, normal, area = box.plane("outlet")
    assert np.allclose(normal, [0, 1, 0]) and area == pytest.approx(0.06 * 0.03, rel=1e-12)


def test_a_curved_vessel_is_seen_by_its_corners(tmp_path):
    """A second-order (curved) gmsh cylinder: the particles see its elements'
    straight-sided chords, so it holds the same points as the first-order mesh with
    the same corners (every point well inside, none outside the circle)."""
    import gmsh

    from meshes import cylinder_bed
    from meshes.tagging import gmsh_session

    with gmsh_session():
        cylinder_bed(radius=R, height=H, h=CELL)
        gmsh.model.mesh.setOrder(2)
        gmsh.write(str(tmp_path / "curved.msh"))
    curved = VesselGeometry(tmp_path / "curved.msh")
    x = np.random.default_rng(4).uniform([-1.2 * R, 0.01, -1.2 * R], [1.2 * R, H - 0.01, 1.2 * R],
                                         (5000, 3))
    rho = np.hypot(x[:, 0], x[:, 2])
    inside = curved.contains(x)
    assert inside[rho < R - CELL ** 2 / (8 * R) * 1.5].all() and not inside[rho > R].any()
    assert np.allclose(curved.plane("outlet")[1], [0, 1, 0])


def test_random_places_do_not_overlap(cylinder):
    """Random sequential addition in the cylinder: every centre inside it, a radius
    clear of its walls, no two closer than the largest diameter; and asked for more
    than the region holds, a refusal that says so."""
    from types import SimpleNamespace

    from gasgrain.bed.fill import random_places

    fill = SimpleNamespace(region_lo=[], region_hi=[])
    scene = SimpleNamespace(fill=fill)
    d = np.full(600, 0.004)
    x = random_places(scene, cylinder, d, np.random.default_rng(0))
    assert len(x) == 600 and cylinder.contains(x).all()
    assert cylinder.clear_of(list(cylinder.groups), x, 0.002 - 1e-4).all()
    gaps = np.linalg.norm(x[:, None] - x[None], axis=2) + np.eye(len(x))
    assert gaps.min() >= 0.004
    with pytest.raises(SceneError, match="found room for"):
        random_places(scene, cylinder, np.full(20000, 0.004), np.random.default_rng(0))


def test_a_bed_let_go_at_rest_is_not_settled_before_it_has_fallen(tmp_path):
    """200 beads of 5 mm placed at random in the quick silo's upper part and let go at
    rest, their rest checked every DEM step: in free fall the rms speed is g t, under the
    0.02 m/s rest speed for the first 2 ms, so a rest check alone would stop there with
    the beads in mid-air. Settling instead ends after they have landed: later than
    10 x 0.02 / g (20 ms, when rest is first checked) and with the beads' mean height
    lowered by more than a bead diameter."""
    import tomllib

    from gasgrain.bed.run import BedRun
    from gasgrain.bed.settling import settle
    from gasgrain.scene import load
    from tests.gasgrain.test_bed_scene import SCENES, write

    raw = tomllib.loads((SCENES / "silo.toml").read_text())
    raw["fill"] = {"method": "random", "region_lo": [-0.02, 0.06, -0.02],
                   "region_hi": [0.02, 0.09, 0.02]}
    scene = load(write(tmp_path, raw), ["quick=true", "species.0.count=200",
                                        "settle.check_every=1e-9", "settle.max_time=0.5"])
    run = BedRun(scene, tmp_path / "out", say=lambda *a, **k: None)
    start = float(run.particles.x[:, 1].mean())
    settling = settle(run)
    assert settling["settled"] and settling["settle_time"] > 10 * 0.02 / 9.81
    assert float(run.sim.positions[:, 1].mean()) < start - 0.005
