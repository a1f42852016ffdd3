"""Scenes with [[materials]]: two particle materials and a wall material under
Hertz-Mindlin with EPSD rolling resistance (demos/scenes/two_materials.toml).

Default tier: the scene loads, the bed's composition and the pair override reach the
contact model, and bad material input is refused before any work, naming the key.
Also the cylinder of demos/cylinder_bed.py (a gmsh vessel) with two materials,
settled and coupled, serially and on 2 ranks (a few seconds each). Slow tier: the
scene runs end to end through the command line, serially and on 2 ranks: the rain fill and settling (DEM only), then a coupled run; both write their
summary with the same bed (the settled bed is the same file), and the bed holds both
materials near the requested half and half (a binomial draw of N spheres: within
4 standard deviations, 2 / sqrt(N))."""

import json
import subprocess
import sys

import numpy as np
import pytest

from gasgrain.cases import cases_of
from gasgrain.fluidised_bed import contact_law, load_settled, settled_path
from gasgrain.materials import bed_density
from gasgrain.scene import SceneError, load
from tests.support.demos import ROOT
from tests.support.processes import CASES, MPIEXEC

SCENE = ROOT / "demos" / "scenes" / "two_materials.toml"
SHORT = ["cases.duration=0.02", "cases.sample_after=0.01", "cases.inflow=[2.4]",
         "gas.gas_dt=1e-3"]


def test_scene_builds_its_contact_model():
    scene = load(SCENE)
    model = contact_law(scene, cases_of(scene)[0])
    assert model.law == "hertz_mindlin" and model.rolling == "epsd"
    assert [m.name for m in model.materials] == ["glass", "polymer", "steel"]
    assert model.pair("glass", "polymer")["restitution"] == 0.5  # the override
    # the mixed glass-steel friction: harmonic mean of 0.3 and 0.2
    assert model.pair("glass", "steel")["friction"] == pytest.approx(2 * 0.3 * 0.2 / 0.5, rel=1e-15)
    assert bed_density(scene) == pytest.approx(0.5 * (2500 + 1000), rel=1e-15)


@pytest.mark.parametrize("override, words", [
    ("particles.materials=['glass', 'sand']", "'sand' is not defined"),
    ("particles.fractions=[1.0]", "one number fraction per"),
    ("contact.model='linear'", "stiffness"),
    ("contact.scale_contacts=true", "scale_contacts"),
    ("contact.rotation=false", "rolling"),
    ("contact.restitution=0.3", "with [[materials]] set it in each"),
])
def test_bad_material_input_is_refused(override, words):
    with pytest.raises(SceneError, match=words.replace("[", r"\[")):
        load(SCENE, [override])


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_two_material_scene_runs(tmp_path, ranks):
    out, cache = tmp_path / "out", tmp_path.parent / "cache"
    cmd = [sys.executable, "-m", "gasgrain.cli", "run", str(SCENE), "-o", str(out),
           "--cache", str(cache), *[a for s in SHORT for a in ("--set", s)]]
    if ranks > 1:
        cmd = [str(MPIEXEC), "-n", str(ranks), *cmd]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-2000:]
    (case,) = json.loads((out / "summary.json").read_text())["cases"]
    assert case["n"] > 1000 and case["particle_steps"] > 0
    scene = load(SCENE, SHORT)
    bed = load_settled(settled_path(scene, cases_of(scene)[0], cache))
    share = np.mean(bed["materials"] == 0)
    assert abs(share - 0.5) < 4 * 0.5 / np.sqrt(len(bed["materials"]))


@pytest.mark.parametrize("ranks", [1, 2])
def test_two_materials_in_a_gmsh_vessel(run_case, ranks):
    """The cylinder of demos/cylinder_bed.py: glass and polymer in turn, steel walls;
    settled, then five coupled gas steps; no particle lost, both materials present in
    equal numbers (assigned in turn), and on 2 ranks particles crossed between them."""
    result = run_case(CASES / "vessel_materials_case.py", ranks)
    assert result["n_end"] == result["n"] > 500
    glass, polymer, steel = result["materials"]
    assert abs(glass - polymer) <= 1 and steel == 0
    if ranks > 1:
        assert result["migrated"] > 0
