"""Bed scenes (kind = "bed") on load: the shipped ones read, [quick] lays its values
under the command line's, and every bad input is refused before any work with one
line naming the key, the value and what is allowed."""

import copy
import json
import tomllib
from pathlib import Path

import pytest

from gasgrain.bed.model import BedScene
from gasgrain.scene import SceneError, load
from tests.support.demos import ROOT

SCENES = ROOT / "demos" / "scenes"


def base() -> dict:
    """The shipped silo as raw TOML data (the cases below change one thing in it)."""
    return tomllib.loads((SCENES / "silo.toml").read_text())


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"


def write(tmp_path: Path, raw: dict) -> Path:
    """raw as a TOML file: top-level values, then [tables] and [[arrays of tables]]."""
    lines = [f"{k} = {toml_value(v)}" for k, v in raw.items() if not isinstance(v, (dict, list))
             or (isinstance(v, list) and not (v and all(isinstance(t, dict) for t in v)))]
    for k, v in raw.items():
        if isinstance(v, dict):
            lines += [f"[{k}]"] + [f"{a} = {toml_value(b)}" for a, b in v.items()]
        elif isinstance(v, list) and v and all(isinstance(t, dict) for t in v):
            for t in v:
                lines += [f"[[{k}]]"] + [f"{a} = {toml_value(b)}" for a, b in t.items()]
    path = tmp_path / "scene.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_shipped_scenes_load():
    """Every shipped scene loads, in full and in its quick mode."""
    from gasgrain.bed.sweep import BedSweep
    from gasgrain.scene_model import StudyScene

    for path in sorted(SCENES.glob("*.toml")):
        for sets in ([], ["quick=true"] if "[quick]" in path.read_text() else []):
            scene = load(path, sets)
            assert isinstance(scene, (BedScene, BedSweep, StudyScene)), path
    for name in ("silo", "cylinder_bed"):
        scene = load(SCENES / f"{name}.toml")
        assert isinstance(scene, BedScene)
        assert scene.species[0].material == "default"  # the implicit material of [contact]
    assert load(SCENES / "cylinder_bed.toml").gas is not None
    assert load(SCENES / "silo.toml").gas is None
    assert isinstance(load(SCENES / "paper_box_bed.toml"), BedSweep)


def test_quick_lies_under_the_command_line():
    quick = load(SCENES / "silo.toml", ["quick=true"])
    assert quick.species[0].count == 900 and quick.species[0].diameter == 0.005
    assert quick.species[0].name == "beads"  # entries of [[species]] merged, not replaced
    assert quick.run.duration == 0.5
    mine = load(SCENES / "silo.toml", ["quick=true", "run.duration=0.2"])
    assert mine.run.duration == 0.2
    assert load(SCENES / "silo.toml").run.duration == 2.2


def test_set_reaches_an_entry_of_an_array_of_tables():
    scene = load(SCENES / "silo.toml", ["species.0.count=123", "boundaries.0.open_at=0.5"])
    assert scene.species[0].count == 123 and scene.boundaries[0].open_at == 0.5
    for bad, words in [("species.3.count=1", "not an entry of the scene's 1 tables"),
                       ("species.count=1", "species is not a table"),
                       ("species.x.count=1", "use section.key=value")]:
        with pytest.raises(SceneError, match=words):
            load(SCENES / "silo.toml", [bad])


def edit(raw: dict, path: str, value):
    """raw with path ('a.b', 'species.0.count'; value None deletes) set."""
    raw = copy.deepcopy(raw)
    keys = [int(k) if k.isdigit() else k for k in path.split(".")]
    table = raw
    for k in keys[:-1]:
        table = table[k] if isinstance(k, int) or k in table else table.setdefault(k, {})
    if value is None:
        del table[keys[-1]]
    else:
        table[keys[-1]] = value
    return raw


BAD = [
    # (path, value, words the message must hold)
    ("vesel", {"mesh": "x"}, ["unknown section [vesel]", "did you mean 'vessel'"]),
    ("vessel.genrator", "silo", ["vessel.genrator", "did you mean 'generator'"]),
    ("vessel.mesh", "vessel.msh", ["exactly one of mesh", "generator"]),
    ("vessel.generator", "", ["exactly one of mesh"]),
    ("vessel.generator", "torus", ["vessel.generator", "'torus'", "one of"]),
    ("vessel.parameters.radious", 0.04, ["vessel.parameters.radious", "did you mean 'radius'"]),
    ("vessel.parameters.h", -0.01, ["vessel.parameters.h", "> 0"]),
    ("vessel.parameters.h", "fine", ["vessel.parameters.h", "> 0"]),
    ("vessel.gravity", [0, 0, 0], ["vessel.gravity", "needs gravity"]),
    ("vessel.gravity", [0, -9.81], ["vessel.gravity", "three numbers"]),
    ("boundaries.3", None, ["'top'", "no [[boundaries]] table"]),
    ("boundaries.3.group", "floor", ["'floor' 2 times"]),
    ("boundaries.3.group", "lid", ["'lid' is not in the vessel's mesh"]),
    ("boundaries.1.particles", "gone", ["boundaries[1].particles", "'wall', 'open'"]),
    ("boundaries.1.velocity", 1.0, ["velocity", "gas = 'inlet' only"]),
    ("boundaries.1.open_at", 0.1, ["open_at", "particles = 'open' only"]),
    ("boundaries.0.open_at", 5.0, ["open_at = 5", "before the run's end"]),
    ("boundaries.0.gas", "inlet", ["gas inlet", "no [gas] table"]),
    ("boundaries.0.velocity", [[0.2, 1.0], [0.1, 2.0]], ["velocity", "rising order"]),
    ("boundaries.0.velocity", [[0, -1.0]], ["velocity", "[t, value] pairs"]),
    ("boundaries", {"group": "floor"}, ["[[boundaries]] tables"]),
    ("species.0.density", None, ["species[0] (beads) has no density"]),
    ("species.0.mass", 0.1, ["exactly one of count and mass"]),
    ("species.0.count", None, ["exactly one of count and mass"]),
    ("species.0.count", -5, ["species[0].count", ">= 0"]),
    ("species.0.count", 2.5, ["species[0].count", "whole number"]),
    ("species.0.diameter", -0.004, ["species[0].diameter", ">= 0"]),
    ("species.0.diameter", None, ["needs diameter > 0"]),
    ("species.0.distribution", "normal", ["'normal' needs std > 0"]),
    ("species.0.distribution", "lognormal", ["'lognormal' needs sigma > 0"]),
    ("species.0.distribution", "uniform", ["'uniform' needs 0 < min_diameter < max_diameter"]),
    ("species.0.distribution", "table", ["'table' needs sizes"]),
    ("species.0.distribution", "gaussian", ["species[0].distribution", "one of"]),
    ("species.0.sizes", [[0.004, -1]], ["species[0].sizes", "both > 0"]),
    ("species.0.material", "steel", ["material 'steel' is not defined"]),
    ("species.0.count", 10 ** 12, ["particles, beyond"]),
    ("species.0.colour", "red", ["species[0].colour", "known"]),
    ("species", [], ["no [[species]] table"]),
    ("fill.region_lo", [0, 0, 0], ["region_lo and fill.region_hi go together"]),
    ("fill.pitch", 0.9, ["fill.pitch", ">= 1"]),
    ("fill.height", 0.05, ["fill.height = 0.05", "rain fill only", "fill.method = 'rain'"]),
    ("fill.height", -0.05, ["fill.height", ">= 0"]),
    ("fill.file", "bed.csv", ["fill.file", "method = 'file' only"]),
    ("fill.method", "file", ["fill.file = ''", "no such file"]),
    ("fill.method", "pour", ["fill.method", "'lattice', 'rain', 'random', 'file'"]),
    ("settle.rest_speed", 0.0, ["settle.rest_speed", "> 0"]),
    ("run.duration", None, ["[run] has no duration"]),
    ("run.duration", float("inf"), ["run.duration = inf", "not a finite number"]),
    ("run.duration", "2 s", ["run.duration", "expected a number"]),
    ("probes.0.name", "particles", ["[[probes]] name 'particles' is given twice"]),
    ("probes.0.boundary", "floor", ["particles leave only through an open boundary"]),
    ("probes.0.boundary", "orifce", ["'orifce' is not a [[boundaries]] group",
                                     "did you mean 'orifice'"]),
    ("probes.0.kind", "pressure_drop", ["measures the gas", "no [gas]"]),
    ("probes.0.kind", "temperature", ["probes[0].kind", "one of"]),
    ("probes.1.species", "sand", ["species 'sand' is not a [[species]] name"]),
    ("probes.1.kind", "mixing_index", ["samples one species against the rest"]),
    ("probes.1.radii", [0.02, 0.01], ["probes[1].radii", "r_min < r_max"]),
    ("probes.1.region_lo", [0, 0, 0], ["region_lo and region_hi go together"]),
    ("probes.0.species", "beads", ["select particles", "measures a boundary"]),
    ("species.0.coarse_grain", 2.0, ["coarse_grain scales the gas drag", "no [gas]"]),
    ("species.0.coarse_grain", 0.5, ["species[0].coarse_grain", ">= 1"]),
    ("quick", 3, ["[quick] must be a table"]),
    ("scene.quick", "yes", ["scene.quick", "expected bool"]),
]


@pytest.mark.parametrize("path, value, words", BAD, ids=[f"{p}={v!r}"[:60] for p, v, _ in BAD])
def test_bad_input_is_refused_on_load(tmp_path, path, value, words):
    with pytest.raises(SceneError) as err:
        load(write(tmp_path, edit(base(), path, value)))
    message = str(err.value)
    assert "\n" not in message and len(message) < 400, message
    for w in words:
        assert w in message, message


GAS_BAD = [
    ("gas.solver", "ilu", ["gas.solver = 'ilu' needs"], {"gas.discretisation": "taylor-hood"}),
    ("gas.start", 5.0, ["gas.start = 5", "before the run's end"], {}),
    ("gas.drag", "stokes", ["gas.drag", "one of"], {}),
    ("gas.petsc_options", {"ksp_type": {"a": 1}}, ["gas.petsc_options.ksp_type"], {}),
    ("probes.0.heights", [0.01, 0.1], ["give heights (planes) or between (groups)"], {}),
    ("probes.0.heights", [0.05], ["'pressure_drop' takes 2 heights"], {"probes.0.between": []}),
    ("probes.0.heights", [0.05, 0.05], ["are one plane"], {"probes.0.between": []}),
    ("probes.0.heights", [], ["needs between = [group, group], heights", "bed_fractions"],
     {"probes.0.between": []}),
    ("probes.1.heights", [0.05, 0.06], ["'gas_flow' takes 1 height"], {"probes.1.boundary": ""}),
    ("probes.2.heights", [0.05], ["kind = 'bed_height' takes none"], {}),
    ("probes.0.bed_fractions", [0.15, 0.85], ["bed_fractions", "not with between"], {}),
    ("probes.1.bed_fractions", [0.15, 0.85], ["bed_fractions",
                                              "pressure_drop or pressure_gradient"],
     {"probes.1.boundary": ""}),
    ("probes.0.kind", "pressure_gradient", ["'pressure_gradient' is fitted between two planes",
                                            "not between"], {}),
    ("probes.0.kind", "pressure_gradient", ["give heights = [h1, h2] (m) or bed_fractions"],
     {"probes.0.between": []}),
    ("probes.0.bed_fractions", [0.85, 0.15], ["probes[0].bed_fractions",
                                              "0 <= f1 < f2 <= 1"], {}),
    ("probes.0.bed_fractions", [0.5, 1.5], ["probes[0].bed_fractions"], {}),
    ("probes.1.heights", [0.01, 0.02, 0.03], ["probes[1].heights", "one height"], {}),
    ("probes.1.heights", ["top"], ["probes[1].heights"], {}),
    ("boundaries.1.gas", "wall", ["no boundary is a gas inlet or outlet"],
     {"boundaries.0.gas": "wall", "boundaries.0.velocity": 0.0}),
]


@pytest.mark.parametrize("path, value, words, also", GAS_BAD, ids=[g[0] for g in GAS_BAD])
def test_bad_gas_input_is_refused_on_load(tmp_path, path, value, words, also):
    raw = tomllib.loads((SCENES / "cylinder_bed.toml").read_text())
    for p, v in also.items():
        raw = edit(raw, p, v)
    with pytest.raises(SceneError) as err:
        load(write(tmp_path, edit(raw, path, value)))
    for w in words:
        assert w in str(err.value), str(err.value)


STUDY_BAD = [
    ("study.analysis", "minimum_fluidisation", ["study.analysis", "one of 'fluidisation'"]),
    ("study.analysis", None, ["[study] has no analysis"]),
    ("study.velocities", [], ["study.velocities", "non-empty list of numbers > 0"]),
    ("study.velocities", [0.5, -1.0], ["study.velocities", "> 0"]),
    ("study.inlet", "walls", ["study.inlet = 'walls' is not a gas inlet", "['inlet']"]),
    ("study.outlet", "top", ["study.outlet = 'top' is not a gas outlet"]),
    ("study.sample_after", -0.1, ["study.sample_after", ">= 0"]),
    ("study.steps", 3, ["unknown key study.steps"]),
    ("sweep", {"run.duration": [0.1, 0.2]}, ["[study] sweeps the inlet's velocity itself"]),
    ("gas", None, ["needs the gas: add [gas]"]),
    ("study.velocities", [0.5, 0.5], ["study.velocities lists 0.5 m/s more than once"]),
    ("run.duration", None, ["[sweep] run 0 (boundaries.0.velocity = 0.4)", "no duration"]),
]


@pytest.mark.parametrize("path, value, words", STUDY_BAD, ids=[f"{p}={v!r}"[:50] for p, v, _ in STUDY_BAD])
def test_bad_study_input_is_refused_on_load(tmp_path, path, value, words):
    """The fluidisation study's table, checked on load like every other."""
    raw = tomllib.loads((SCENES / "cylinder_fluidisation.toml").read_text())
    with pytest.raises(SceneError) as err:
        load(write(tmp_path, edit(raw, path, value)))
    for w in words:
        assert w in str(err.value), str(err.value)


def test_a_study_is_a_sweep_of_the_inlet_velocity():
    """[study] becomes one run per velocity, each with the study's probes."""
    sweep = load(SCENES / "cylinder_fluidisation.toml", ["quick=true"])
    assert [values for _, values, _ in sweep.runs] == [[0.4], [0.7], [1.0], [1.8]]
    scene = sweep.runs[2][2]
    assert scene.boundary("inlet").velocity == 1.0 and scene.run.duration == 0.3
    assert {p.name for p in scene.probes} >= {"study_drop_Pa", "study_wall_load_N"}
    assert sweep.study["inlet"] == "inlet" and sweep.study["outlet"] == "outlet"


BOX_GEO = """SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 0.04, 0.06, 0.04};
Physical Surface("floor") = {3};
Physical Surface("top") = {4};
Physical Surface("walls") = {1, 2, 5, 6};
Physical Volume("vessel") = {1};
Mesh.CharacteristicLengthMax = 0.01;
"""


def geo_scene(tmp_path: Path, geo: str = BOX_GEO) -> dict:
    """A DEM-only bed of 200 beads in the gmsh script `geo` (a 40 x 60 x 40 mm box)."""
    (tmp_path / "box.geo").write_text(geo)
    return {"scene": {"kind": "bed"}, "vessel": {"mesh": "box.geo"},
            "boundaries": [{"group": g} for g in ("floor", "top", "walls")],
            "species": [{"name": "beads", "diameter": 0.004, "density": 1000.0,
                         "count": 200}],
            "settle": {"max_time": 0.2}, "run": {"duration": 0.02},
            "probes": [{"name": "top_m", "kind": "bed_height"}]}


def test_a_geo_script_and_its_groups(tmp_path):
    """A gmsh .geo script: its physical surfaces are the groups, read on load without
    meshing; one without a physical volume, or one gmsh cannot read, is refused."""
    scene = load(write(tmp_path, geo_scene(tmp_path)))
    assert scene.vessel.mesh == str(tmp_path / "box.geo")
    no_volume = BOX_GEO.replace('Physical Volume("vessel") = {1};', "")
    with pytest.raises(SceneError, match="defines no Physical Volume"):
        load(write(tmp_path, geo_scene(tmp_path, no_volume)))
    with pytest.raises(SceneError, match="box.geo.*gmsh cannot read it"):
        load(write(tmp_path, geo_scene(tmp_path, "Box(1) = {0, 0;\n")))
    with pytest.raises(SceneError, match="'lid' is not in the vessel's mesh"):
        load(write(tmp_path, edit(geo_scene(tmp_path), "boundaries.1.group", "lid")))


def test_a_mesh_file_and_its_groups(tmp_path):
    """A gmsh file's surface groups are read on load: a role per group, no others."""
    from meshes import cylinder_bed
    from meshes.tagging import gmsh_session

    with gmsh_session():
        cylinder_bed(radius=0.03, height=0.1, h=0.015, path=tmp_path / "v.msh")
    raw = tomllib.loads((SCENES / "cylinder_bed.toml").read_text())
    raw["vessel"] = {"mesh": "v.msh"}
    assert load(write(tmp_path, raw)).vessel.mesh == str(tmp_path / "v.msh")
    with pytest.raises(SceneError, match="'outlet'.*no \\[\\[boundaries\\]\\] table"):
        load(write(tmp_path, edit(raw, "boundaries.1", None)))
    (tmp_path / "bad.msh").write_text("not a mesh")
    with pytest.raises(SceneError, match="cannot be read as a mesh"):
        load(write(tmp_path, edit(raw, "vessel.mesh", "bad.msh")))
    with pytest.raises(SceneError, match="no such file"):
        load(write(tmp_path, edit(raw, "vessel.mesh", "missing.msh")))
