"""Each run of the fluidised-bed study is a bed scene (kind = "bed"): the run written by
hand as a scene file (the box generator with its inlet, outlet and walls, the study's
settled bed as fill.file with its contact springs, no settling, the study's sampling
and probes) and run as a user runs it, `gasgrain run`, samples what the study's own
run samples.

Reference: the study's RunResult of the same run (gasgrain.fluidised_bed.run_inflow).
Both runs compute the same digits, so the bound is the 9 significant digits that
probes.csv keeps: every sampled pressure drop, in-bed gradient and wall load (and
each sample's time) within 1e-8 relative of the study's (9 significant digits are
within 5e-9 of themselves), the rise of the mean height within 4e-9. What this guards
is that the scene the guide tells a user to write is the one the study runs.
"""

import csv
import subprocess
import sys

import numpy as np
import pytest

from gasgrain.cases import cases_of
from gasgrain.correlations import G
from gasgrain.fluidised_bed import run_inflow, settled_bed, settled_path
from gasgrain.scene import load
from tests.support.demos import ROOT, SCENE

SIZE, CELLS, U = [0.03, 0.09, 0.03], [3, 9, 3], 0.8
STUDY = [f"vessel.size={SIZE}", f"vessel.cells={CELLS}", "cases.resolved=[0.006]",
         "cases.coarse_grain=[]", "cases.duration=0.1", "cases.sample_after=0.02",
         "output.sample_every=0.01"]

SCENE_FILE = """
[scene]
kind = "bed"
name = "study_run"

[vessel]
generator = "box"
parameters = {{size = {size}, cells = {cells}}}

[[boundaries]]
group = "inlet"
gas = "inlet"
velocity = {u}

[[boundaries]]
group = "outlet"
gas = "outlet"

[[boundaries]]
group = "walls"

[[species]]
name = "default"
diameter = 0.006
material = "default"

[[materials]]
name = "default"
density = 1000.0
stiffness = 1.0e4
restitution = 0.5
friction = 0.1

[fill]
method = "file"
file = "{bed}"

[settle]
max_time = 0.0

[gas]

[run]
duration = 0.1

[output]
sample_every = 0.01
sample_start = 0.02

[[probes]]
name = "drop"
kind = "pressure_drop"
between = ["inlet", "outlet"]

[[probes]]
name = "band"
kind = "pressure_gradient"
heights = [{low}, {high}]

[[probes]]
name = "mean_height"
kind = "mean_height"

[[probes]]
name = "walls"
kind = "wall_load"

[[probes]]
name = "mass"
kind = "mass"
"""


def test_a_study_run_written_as_a_bed_scene(tmp_path):
    scene = load(SCENE, STUDY)
    (case,) = cases_of(scene)
    bed = settled_bed(scene, case, tmp_path)
    assert scene.materials[0].name == "default"  # the scene's [particles] and [contact]
    study = run_inflow(scene, case, bed, U, None)
    h = bed["packing"]["height"]
    path = tmp_path / "study_run.toml"
    path.write_text(SCENE_FILE.format(size=SIZE, cells=CELLS, u=U,
                                      bed=settled_path(scene, case, tmp_path),
                                      low=0.15 * h, high=0.85 * h))
    done = subprocess.run([sys.executable, "-m", "gasgrain.cli", "run", str(path), "-o",
                           str(tmp_path / "out")], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-2000:]
    with (tmp_path / "out" / "probes.csv").open() as fh:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(fh)]
    sampled = [r for r in rows if r["time"] >= 0.02 - 1e-9][:len(study.times)]
    got = {k: np.array([r[k] for r in sampled]) for k in rows[0]}
    rho_g_g = scene.gas.density * G
    assert got["time"] == pytest.approx(study.times, rel=1e-8)
    assert (got["drop"] - rho_g_g * SIZE[1]) / h == pytest.approx(study.gradients, rel=1e-8)
    assert got["band"] - rho_g_g == pytest.approx(study.band_gradients, rel=1e-8)
    # the rise, a few 1e-5 of the height, from two 9-digit heights of 0.032 m (each to
    # 1.6e-9 of itself)
    assert got["mean_height"] / rows[0]["mean_height"] - 1 == pytest.approx(
        study.expansion, rel=0, abs=4e-9)
    assert got["walls"] / (got["mass"] * G) == pytest.approx(study.wall_load, rel=1e-8)
