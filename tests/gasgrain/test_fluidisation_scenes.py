"""The shipped fluidisation studies (the fluidised-bed scene, and bed scenes with
[study] analysis = "fluidisation"), run as a user runs them: `gasgrain run SCENE --set
quick=true`, serially and on 2 ranks (the runs one after another, each decomposed)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from tests.gasgrain.test_bed_scene import SCENES
from tests.support.demos import ROOT
from tests.support.processes import MPIEXEC


def quick_study(scene: str, tmp_path, ranks: int, result: str = "study.json") -> dict:
    """The `result` file of the scene's quick study (a bed scene's study.json, after
    checking its table and figure are written)."""
    out = tmp_path / "study"
    mpi = [str(MPIEXEC), "-n", str(ranks)] if ranks > 1 else []
    done = subprocess.run(mpi + [sys.executable, "-m", "gasgrain.cli", "run",
                                 str(SCENES / scene), "--set", "quick=true", "-o", str(out),
                                 "--cache", str(tmp_path / "cache")],
                          capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    print(done.stdout[-600:])
    if result == "study.json":
        assert (out / "study.png").is_file() and (out / "study.csv").is_file()
    return json.loads((out / result).read_text())


def packed_runs_carried(r: dict) -> np.ndarray:
    """In the packed runs, gas plus walls over the bed's buoyant weight (1: carried)."""
    grad, line = np.array(r["gradient_mean"]), r["liftoff_gradient"]
    packed = np.array([x == "packed" for x in r["regime"]])
    return grad[packed] / line - np.array(r["wall_load"])[packed]


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_fluidisation_study_of_a_cylinder(tmp_path, ranks):
    """The quick fluidisation study of the cylinder (2,100 beads of 4 mm at 0.4, 0.7,
    1.0 and 1.8 m/s, 0.3 s each, sampled after 0.15 s; the Ergun/Eq. 34 lift-off is
    about 1.15 m/s):
    - the three slower runs stay packed, the fastest lifts;
    - the lifted bed's plateau is its buoyant weight per height within 10 % (Eq. 34:
      the gas carries the bed);
    - in the packed runs the gas and the walls carry the bed: gradient / Eq. 34 line
      minus the walls' share is 1 within 3 %;
    - the packed runs follow Ergun's curve in shape, each within 5 % of c x Ergun (c
      the packed branch's fitted scale, below 1 on these 12 mm cells, 3 d: the coarse
      cells' deficit of docs/guide/bed_scenes.md, not asserted).
    study.json, study.csv and study.png are written. On 2 ranks the same holds."""
    r = quick_study("cylinder_fluidisation.toml", tmp_path, ranks)
    assert r["regime"][:3] == ["packed"] * 3 and r["regime"][3] != "packed"
    assert abs(r["plateau_error_all_lifted"]) < 0.10
    assert np.all(np.abs(packed_runs_carried(r) - 1.0) < 0.03), packed_runs_carried(r)
    grad, ergun = np.array(r["gradient_mean"]), np.array(r["ergun"])
    packed = np.array([x == "packed" for x in r["regime"]])
    assert np.all(np.abs(grad[packed] / (r["ergun_scale"] * ergun[packed]) - 1.0) < 0.05)


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_fluidisation_study_of_the_papers_box(tmp_path, ranks):
    """The paper's box as a bed scene, quick (11,172 beads of 6 mm rain-filled and
    settled, then 0.4 and 2.0 m/s for 0.15 s each, sampled after 0.05 s; Eq. 34's
    lift-off at the bed's void is about 1.27 m/s):
    - 0.4 m/s stays packed, 2.0 m/s lifts;
    - the packed run's in-bed gradient (fitted between 15 and 85 % of the bed's
      height) is Ergun's (Eq. 33) within 15 %: the spread of Ergun's own constants
      (150 / 1.75, against Macdonald et al.'s 180 / 1.8 for smooth spheres, 20 % in
      the viscous term), on cells of 1.7 d where the coupled sub-box reads within 6 %
      (benchmarks/README.md, cell_size); measured -3.0 % (-1.8 % on 2 ranks), and
      -9.8 % (-9.4 %) as the whole drop per height, which the top's cell lowers;
    - in that run the gas and the walls carry the bed: gradient / Eq. 34 line minus
      the walls' share is 1 within 3 % (the momentum balance of a bed at rest);
    - the lifted bed's plateau is its buoyant weight per height within 10 % (Eq. 34).
    The same on 2 ranks."""
    r = quick_study("paper_box_bed.toml", tmp_path, ranks)
    assert r["regime"][0] == "packed" and r["regime"][1] != "packed"
    assert abs(r["ergun_error_prelift"]) < 0.15
    assert np.all(np.abs(packed_runs_carried(r) - 1.0) < 0.03), packed_runs_carried(r)
    assert abs(r["plateau_error_all_lifted"]) < 0.10


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_quick_fluidised_bed_scene(tmp_path, ranks):
    """The fluidised-bed scene's quick study (`scene.study = "quick"`): the paper's box
    with its 6 mm bed resolved and as a coarse grain of d_f = 4 mm (s = 1.5), at 0.4 and
    2.0 m/s for 0.15 s each, sampled after 0.05 s (Eq. 34's lift-off at the bed's void:
    1.26 and 0.98 m/s). For each case, with the bounds of the paper's box as a bed
    scene above: 0.4 m/s stays packed, 2.0 m/s lifts; the packed run's in-bed gradient
    (the slope between 15 and 85 % of the bed's height) is Ergun's within 15 %, gas and
    walls carry the packed bed within 3 %, and the lifted bed's plateau is its buoyant
    weight within 10 %."""
    cases = quick_study("fluidised_bed.toml", tmp_path, ranks, "summary.json")["cases"]
    assert [c["case"] for c in cases] == ["resolved_6mm", "cg_4mm_in_6mm"]
    for r in cases:
        assert r["regime"][0] == "packed" and r["regime"][1] != "packed", r["regime"]
        assert abs(r["ergun_error_prelift"]) < 0.15
        assert np.all(np.abs(packed_runs_carried(r) - 1.0) < 0.03), packed_runs_carried(r)
        assert abs(r["plateau_error_all_lifted"]) < 0.10
