"""Scene files: defaults, overrides and errors that name the field and the fix."""

import subprocess
import sys
from pathlib import Path

import pytest

from gasgrain.cli import fresh_folder, main
from gasgrain.cases import run_duration
from gasgrain.scene import PRESETS, SceneError, load, parse_override, schema_markdown
from tests.support.demos import ROOT, SCENE


def write(tmp_path, text):
    p = tmp_path / "scene.toml"
    p.write_text(text)
    return p


def test_shipped_scene_is_the_paper_bed():
    s = load(SCENE)
    assert s.vessel.size == [0.102, 0.306, 0.102] and s.vessel.cells == [10, 30, 10]
    assert (s.contact.stiffness, s.contact.restitution, s.contact.friction) \
        == (1e4, 0.5, 0.1)
    assert (s.gas.density, s.gas.viscosity) == (1.2, 1.8e-5)
    assert s.cases.inflow == PRESETS["demo"]["inflow"]


def test_overrides_and_presets():
    s = load(SCENE, ["study=full", "gas.gas_dt=1e-3", "cases.inflow=[0.5, 1.0]"])
    assert s.scene.study == "full" and s.gas.gas_dt == 1e-3
    assert s.cases.inflow == [0.5, 1.0]
    assert s.cases.resolved == PRESETS["full"]["resolved"]
    assert parse_override("walls=slip") == (["scene", "walls"], "slip")
    s = load(SCENE, ["cases.inflow=[0.4, 1.6]", "cases.duration=[0.4, 2]"])
    assert [run_duration(s, u) for u in (0.4, 1.6)] == [0.4, 2.0]
    assert run_duration(load(SCENE), 1.6) == PRESETS["demo"]["duration"]
    quick = load(SCENE, ["study=full", "quick=true"])  # quick=true wins over the study
    assert quick.scene.study == "quick" and quick.cases.inflow == [0.4, 2.0]
    assert run_duration(quick, 2.0) == PRESETS["quick"]["duration"]


@pytest.mark.parametrize("text, words", [
    ("[contact]\nstifness = 1e4", ["contact.stifness", "did you mean 'stiffness'"]),
    ("[contakt]\nfriction = 0.1", ["[contakt]", "did you mean 'contact'"]),
    ("[contact]\nrestitution = 1.5", ["contact.restitution", "(0, 1]"]),
    ("[contact]\nfriction = -0.1", ["contact.friction", ">= 0"]),
    ("[particles]\ndensity = 0", ["particles.density", "> 0", "kg/m^3"]),
    ("[particles]\ndensity = 'heavy'", ["particles.density", "expected a number"]),
    ("[vessel]\ncells = [10, 30]", ["vessel.cells", "three whole numbers"]),
    ("[gas]\ndrag = 'stokes'", ["gas.drag", "di_felice"]),
    ("[scene]\nstudy = 'huge'", ["scene.study", "'demo', 'full'"]),
    ("[cases]\ncoarse_grain = [[0.006, 0.004]]", ["cases.coarse_grain", "d_fine <= d_coarse"]),
    ("[cases]\nduration = 0.1\nsample_after = 0.2", ["cases.sample_after", "below"]),
    ("[cases]\nduration = [0.4, 2.0]\ninflow = [0.4, 0.8, 1.2]",
     ["cases.duration", "2 entries for 3 inflows", "one per inflow"]),
    ("[cases]\nduration = [0.4, 0.1]\ninflow = [0.4, 0.8]", ["cases.sample_after", "below"]),
    ("[cases]\nduration = [0.4, -2]\ninflow = [0.4, 0.8]", ["cases.duration", "> 0"]),
    ("[cases]\nduration = 'long'", ["cases.duration", "a number or a list"]),
    ("[gas]\ngas_dt = -1e-3", ["gas.gas_dt", "> 0"]),
    ("[cases]\nresolved = [0.006, 0]", ["cases.resolved", "> 0"]),
    ("[cases]\nresolved = [-0.002]", ["cases.resolved", "> 0"]),
    ("[contact]\nrestitution = 0", ["contact.restitution", "(0, 1]"]),
    ("[contact]\ndt_fraction = 2", ["contact.dt_fraction", "largest stable DEM step, t_c/3"]),
    ("[contact]\noverlap_limit = 1.5", ["contact.overlap_limit", "(0, 1)"]),
    ("[vessel]\ntop = 'roof'", ["vessel.top", "'lid', 'open'"]),
    ("[vessel]\ncells = [20, 60, 20]", ["vessel.cells", "5.1 mm", "cut-off 6.6 mm",
                                      "gas.filter_diameters = 1 to 2"]),
    ("[vessel]\ncells = [20, 60, 20]\n[gas]\nfilter_length = 0.003",
     ["vessel.cells", "a smoothing length of 3 mm", "at least 1 diameter"]),
    ("[gas]\nfilter_length = 0.01\nfilter_diameters = 2",
     ["gas.filter_length = 0.01", "gas.filter_diameters = 2", "give one"]),
    ("[gas]\nfilter_diameters = -1", ["gas.filter_diameters", ">= 0"]),
    ("[output]\ncheckpoint_every = 0", ["output.checkpoint_every", "> 0"]),
    ("[gas]\npetsc_options = 3", ["gas.petsc_options", "expected dict"]),
    ("[gas]\nhold_forces = 'sometimes'", ["gas.hold_forces", "'auto'"]),
    ("[gas]\nhold_forces = 1", ["gas.hold_forces", "expected True or False or 'auto'"]),
    ("[gas]\nsolver = 'ilu'\ndiscretisation = 'taylor-hood'",
     ["gas.solver = 'ilu'", "equal-order", "'lagged_lu' or 'auto'"]),
    ("[gas]\nsolver = 'amg'", ["gas.solver", "'auto', 'ilu', 'lu', 'lagged_lu'"]),
])
def test_bad_values_name_the_field_and_the_fix(tmp_path, text, words):
    with pytest.raises(SceneError) as err:
        load(write(tmp_path, text))
    for w in words:
        assert w in str(err.value)


def test_files_that_cannot_be_read(tmp_path):
    with pytest.raises(SceneError, match="does not exist"):
        load(tmp_path / "missing.toml")
    with pytest.raises(SceneError, match="not valid TOML"):
        load(write(tmp_path, "[gas\n"))
    with pytest.raises(SceneError, match="key=value"):
        load(SCENE, ["gas.gas_dt"])


def test_scene_values_are_data_not_code(tmp_path):
    """A string that looks like code stays a string and fails validation as one, in a
    file and on the command line; nothing is evaluated (the marker file never appears)."""
    marker = tmp_path / "evaluated"
    code = f"__import__('pathlib').Path('{marker}').touch()"
    with pytest.raises(SceneError, match="expected a number"):
        load(write(tmp_path, f'[particles]\ndensity = "{code}"'))
    with pytest.raises(SceneError, match="expected a number"):
        load(SCENE, [f"particles.density={code}"])
    assert not marker.exists()


def test_cli_reports_scene_errors_without_a_traceback(tmp_path, capsys):
    assert main(["run", str(write(tmp_path, "[gas]\nviscosty = 1e-5"))]) == 2
    err = capsys.readouterr().err
    assert "gas.viscosty" in err and "did you mean 'viscosity'" in err and "Traceback" not in err


def test_earlier_output_is_never_overwritten(tmp_path):
    out = tmp_path / "run"
    assert fresh_folder(out) == out
    out.mkdir()
    (out / "summary.json").write_text("{}")
    assert fresh_folder(out) == tmp_path / "run-2"


def test_schema_doc_is_current():
    """docs/guide/scenes.md is generated from the schema; regenerate it after a change."""
    assert (ROOT / "docs" / "guide" / "scenes.md").read_text() == schema_markdown()


def test_jobs_under_mpiexec_are_refused_before_any_work(tmp_path):
    """Under mpiexec the runs are decomposed one after another: --jobs cannot apply."""
    bin_dir = Path(sys.executable).parent
    out = subprocess.run([str(bin_dir / "mpiexec"), "-n", "2", str(bin_dir / "gasgrain"), "run",
                          str(SCENE), "--jobs", "2", "-o", str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2
    assert "--jobs does not apply" in out.stderr and out.stderr.count("--jobs") == 1
    assert "Traceback" not in out.stderr and not (tmp_path / "out").exists()


def test_cells_finer_than_the_particles_with_a_kernel_of_their_size(tmp_path):
    """gas.filter_diameters = 2 smooths the exchange over 2 diameters of the largest
    particle (12 mm for the preset's 6 mm), so 5.1 mm cells are accepted."""
    scene = load(write(tmp_path, "[vessel]\ncells = [20, 60, 20]\n[gas]\nfilter_diameters = 2"))
    assert scene.gas.smoothing_length(0.006) == pytest.approx(0.012)
