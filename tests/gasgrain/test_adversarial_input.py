"""Input a careless or hostile user gives `gasgrain run` is refused before any work:
exit code 2, one line that names the key, shows the value (shortened) and says what is
allowed; never a traceback, a run that cannot end, or a half-written folder. Each case
is one way a range check alone lets a scene through (inf > 0 holds), one way the
command line or the file system can be wrong, or an input too large to echo."""

import pytest

from gasgrain.cli import main
from gasgrain.scene import SceneError, load
from tests.support.demos import SCENE


def write(tmp_path, text, name="scene.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def refused(tmp_path, text, *words):
    with pytest.raises(SceneError) as err:
        load(write(tmp_path, text))
    message = str(err.value)
    for w in words:
        assert w in message, message
    assert "\n" not in message and len(message) < 400, message
    return message


@pytest.mark.parametrize("text, words", [
    # not finite: each passes 'v > 0' or 'v >= 0' and would run forever or fail deep
    ("[particles]\ndensity = inf", ["density", "inf"]),
    ("[gas]\ngas_dt = nan", ["gas.gas_dt", "nan"]),
    ("[cases]\nduration = inf", ["cases.duration = inf", "not a finite number"]),
    ("[cases]\ninflow = [0.4, inf]", ["cases.inflow[1] = inf", "not a finite number"]),
    ("[vessel]\nsize = [0.1, inf, 0.1]", ["vessel.size[1] = inf"]),
    ("[cases]\ncoarse_grain = [[0.004, nan]]", ["cases.coarse_grain[0][1] = nan"]),
    ("[cases]\nduration = [0.4, -inf]\ninflow = [0.4, 0.8]", ["cases.duration[1] = -inf"]),
    ("[contact]\nfriction = -inf", ["contact.friction = -inf"]),
    ("[output]\nsample_every = inf", ["output.sample_every = inf"]),
    ("[gas]\npetsc_options = {ksp_rtol = nan}", ["gas.petsc_options.ksp_rtol = nan"]),
    ("[[materials]]\nname = 'glass'\ndensity = 2500\nstiffness = inf",
     ["materials[0].stiffness = inf"]),
    ("[contact]\npairs = [{materials = ['a', 'b'], friction = inf}]",
     ["contact.pairs[0].friction = inf"]),
    # a bed that cannot fit its vessel, or a run no machine holds
    ("[cases]\nresolved = [6]", ["6e+03 mm", "does not fit", "sizes are in m"]),
    ("[cases]\nresolved = [1e-5]", ["cases.resolved", "0.01 mm", "particles", "beyond"]),
    ("[vessel]\nsize = [10, 30, 10]", ["cases.resolved", "beyond the 1e+08"]),
    ("[vessel]\nsize = [0.01, 0.306, 0.102]", ["does not fit 2 across"]),
    ("[vessel]\nfill_fraction = 1e-3", ["does not fit", "2 layers in its fill"]),
    ("[cases]\ncoarse_grain = [[0.00001, 0.006]]\nresolved = [0.00001]",
     ["cases.resolved", "beyond"]),
    # runs that would share a name, so a folder
    ("[cases]\ninflow = [0.4, 0.8, 0.4]", ["cases.inflow", "0.4 m/s more than once"]),
    ("[cases]\ninflow = [0.4, 0.40000001]", ["0.4 m/s more than once", "6 significant digits"]),
    ("[cases]\nresolved = [0.006]\ncoarse_grain = [[0.006, 0.006]]",
     ["resolved_6mm more than once", "[d, d]"]),
    ("[cases]\nresolved = [0.006, 0.006]", ["resolved_6mm more than once"]),
    # keys in the wrong place, tables where values go, and the other way round
    ("study = 'full'", ["[study]", "key of [scene]: move it there"]),
    ("[gas]\nstudy = 'full'", ["gas.study", "key of [scene]"]),
    ("[cases]\ngas.gas_dt = 1e-3", ["cases.gas", "[gas] is a section of its own"]),
    ("[[scene]]\nstudy = 'full'", ["[scene] must be a table"]),
    ("[materials]\nname = 'glass'", ["[[materials]] tables"]),
    ("[vessel]\nsize = {x = 0.1}", ["vessel.size", "expected a list of numbers"]),
    ("[cases]\ninflow = [[0.4]]", ["cases.inflow", "expected a list of numbers"]),
    ("[gas.petsc_options]\nksp = {rtol = 1e-3}", ["gas.petsc_options.ksp", "flat"]),
    ("[gas.petsc_options]\n'-ksp_rtol' = 1e-3", ["without its leading '-'"]),
    ("[particles]\nmaterials = [['glass']]", ["particles.materials", "material names"]),
    ("[contact]\npairs = [{materials = ['a', 'b'], friction = {x = 1}}]", ["contact.pairs"]),
    # PETSc options PETSc refuses or never reads (a typo runs with the default, silently)
    ("[gas]\npetsc_options = {ksp_type = 'foo'}", ["PETSc refuses ksp_type = 'foo'", "unknown type"]),
    ("[gas]\npetsc_options = {pc_type = 'nonsense'}", ["pc_type = 'nonsense'"]),
    ("[gas]\npetsc_options = {ksp_rtol = 'tight'}", ["ksp_rtol = 'tight'", "out of range"]),
    ("[gas]\npetsc_options = {ksp_max_it = -5}", ["ksp_max_it = -5"]),
    ("[gas]\npetsc_options = {pc_type = 'lu', pc_factor_mat_solver_type = 'nosuch'}",
     ["pc_factor_mat_solver_type = 'nosuch'", "solver package"]),
    ("[gas]\npetsc_options = {ksp_rtoll = 1e-8}", ["does not read 'ksp_rtoll'", "typo"]),
    ("[gas]\npetsc_options = {pc_type = 'fieldsplit', fieldsplit_q_pc_type = 'lu'}",
     ["does not read 'fieldsplit_q_pc_type'"]),
    # a step no run can afford
    ("[contact]\ndt_fraction = 1e9", ["contact.dt_fraction", "at most 1000"]),
    # sizes too large to echo or to run
    ("[cases]\ninflow = [" + ", ".join(["-0.5"] * 30000) + "]",
     ["cases.inflow = [-0.5, -0.5", "characters)", "> 0"]),
    ("[cases]\ninflow = [" + ", ".join(f"{0.001 * (i + 1):.3f}" for i in range(3000)) + "]",
     ["6000 runs", "beyond the 1000", "split the sweep"]),
    ("[scene]\n" + "k" * 100_000 + " = 1", ["unknown key scene.kkkk", "(100000 characters)"]),
])
def test_refused_with_the_key_and_what_is_allowed(tmp_path, text, words):
    refused(tmp_path, text, *words)


def test_user_petsc_options_that_petsc_takes_are_kept(tmp_path):
    """The trial solve accepts what the gas solver accepts: a Schur field split with
    named inner solvers, a monitor, LU through MUMPS with a MUMPS option."""
    for options in ("{pc_type = 'fieldsplit', pc_fieldsplit_type = 'schur', "
                    "fieldsplit_u_pc_type = 'lu', fieldsplit_p_pc_type = 'jacobi'}",
                    "{ksp_rtol = 1e-12, ksp_monitor = ''}",
                    "{pc_type = 'lu', pc_factor_mat_solver_type = 'mumps', "
                    "mat_mumps_icntl_14 = 50}"):
        scene = load(write(tmp_path, f"[gas]\npetsc_options = {options}"))
        assert scene.gas.petsc_options
    scene = load(SCENE, ["gas.petsc_options.ksp_rtol=1e-9"])
    assert scene.gas.petsc_options == {"ksp_rtol": 1e-9}


def test_files_too_large_or_too_deep(tmp_path):
    write(tmp_path, "[cases]\ninflow = [" + ", ".join(["0.5"] * 300_000) + "]", "big.toml")
    with pytest.raises(SceneError, match=r"big.toml is 1.5 MB; a scene is a few kB"):
        load(tmp_path / "big.toml")
    write(tmp_path, "[cases]\ninflow = " + "[" * 5000 + "]" * 5000, "deep.toml")
    with pytest.raises(SceneError, match="nests arrays or tables deeper"):
        load(tmp_path / "deep.toml")
    (tmp_path / "binary.toml").write_bytes(bytes(range(256)) * 10)
    with pytest.raises(SceneError, match="cannot be read"):
        load(tmp_path / "binary.toml")
    with pytest.raises(SceneError, match="cannot be read"):
        load(tmp_path)  # a folder


@pytest.mark.parametrize("override, words", [
    ("=3", ["'=3'", "key such as gas.gas_dt"]),
    (".x=1", ["key such as"]),
    ("gas.gas_dt.x=1", ["section.key=value", "gas.petsc_options.NAME=value"]),
    ("cases.inflow=" + "[" * 3000 + "]" * 3000, ["nested deeper"]),
    ("cases.inflow=[" + ",".join(["0.5"] * 3000) + "]", ["longer than 10000 characters"]),
    ("cases.duration=inf", ["cases.duration = inf", "not a finite number"]),
])
def test_overrides_refused(override, words):
    with pytest.raises(SceneError) as err:
        load(SCENE, [override])
    for w in words:
        assert w in str(err.value), str(err.value)
    assert len(str(err.value)) < 300


def _cli(capsys, *argv):
    code = main(["run", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("case, words", [
    ("jobs -1", ["--jobs -1", "1 or more"]),
    ("jobs 0", ["--jobs 0", "1 or more"]),
    ("output is a file", ["is a file, not a folder"]),
    ("output under a file", ["cannot be written", "Not a directory"]),
    ("output in /proc", ["cannot be written"]),
    ("cache is a file", ["--cache", "is a file"]),
    ("resume a file", ["holds no study to resume"]),
])
def test_command_lines_refused_before_any_work(tmp_path, capsys, case, words):
    """Exit code 2 and one line on stderr; nothing settled, no output folder made."""
    a_file = write(tmp_path, "", "a_file")
    out_dir, cache = tmp_path / "out", tmp_path / "cache"
    extra = {"jobs -1": ["--jobs", "-1"], "jobs 0": ["--jobs", "0"],
             "output is a file": ["-o", a_file], "output under a file": ["-o", a_file / "sub"],
             "output in /proc": ["-o", "/proc/gasgrain-test"],
             "cache is a file": ["--cache", a_file, "-o", out_dir]}.get(case)
    if case == "resume a file":
        code, out, err = _cli(capsys, "--resume", a_file, "--cache", cache)
    else:
        code, out, err = _cli(capsys, SCENE, *(extra + (["-o", out_dir] if "-o" not in extra else [])
                                               + ["--cache", cache] * ("--cache" not in extra)))
    assert code == 2, (out, err)
    for w in words:
        assert w in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "settling" not in out and not cache.exists() and not out_dir.exists()


@pytest.mark.parametrize("args, words", [
    (["cylinder", "--radius", "inf"], ["--radius inf", "finite"]),
    (["box", "--size", "1", "nan", "1"], ["--size nan", "finite"]),
    (["cylinder", "--h", "1e-5"], ["~1.2e+13 cells", "beyond the 1e+07", "--h"]),
    (["silo", "--orifice_h", "1e-6"], ["cells", "beyond"]),
    (["box", "--cells", "10000", "10000", "10000"], ["~1e+12 cells", "fewer --cells"]),
    (["cylinder", "--radius", "1e300"], ["~inf cells"]),
    (["cylinder", "--h", "0"], ["h must be > 0"]),
    (["box", "-o", "under_a_file/vessel.msh"], ["-o", "writable .msh path"]),
    (["box", "-o", "a_folder.msh"], ["not a file this process can write"]),
    (["box", "-o", "/proc/vessel.msh"], ["gmsh: Unable to open file"]),
])
def test_mesh_commands_refused(tmp_path, capsys, monkeypatch, args, words):
    """`gasgrain mesh` refuses a size gmsh cannot mesh (a non-finite length: gmsh
    crashes on it) or would take hours over (cells estimated from the volume and h, as
    scenes count them), and an output it cannot write: exit code 2, one line, no file."""
    monkeypatch.chdir(tmp_path)
    write(tmp_path, "", "under_a_file")
    (tmp_path / "a_folder.msh").mkdir()
    argv = ["mesh", *args] + ([] if "-o" in args else ["-o", "vessel.msh"])
    assert main(argv) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "vessel.msh").exists()


def test_a_generator_mesh_too_fine_for_any_run_is_refused_on_load():
    """A bed scene whose generator parameters ask for ~10^12 cells is refused naming
    them and the mesh sizes to raise; one parameter can be set on its own."""
    from tests.gasgrain.test_bed_scene import SCENES

    with pytest.raises(SceneError) as err:
        load(SCENES / "silo.toml", ["vessel.parameters.h=1e-5"])
    assert "vessel.parameters" in str(err.value) and "cells" in str(err.value)
    assert "h, orifice_h" in str(err.value)
    scene = load(SCENES / "silo.toml", ["vessel.parameters.h=0.007"])
    assert scene.vessel.parameters["h"] == 0.007 and scene.vessel.parameters["radius"] == 0.04
