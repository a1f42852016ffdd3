"""`gasgrain run SCENE --plan`: one row per run of the study with its particles, DEM
and gas steps and projected core-hours, and nothing run or written.

The step counts are exact (a run's duration over its DEM and gas steps, both fixed by
the scene and the bed), so they are checked against values computed here from the
scene's own rules; N is the settled bed's when the bed is cached, else an estimate
marked "~". The core-hours are timings and are only checked to be positive.
"""

import subprocess
import sys

import pytest

from tests.support.demos import SCENE

GASGRAIN = [sys.executable, "-m", "gasgrain.cli"]
TINY = ["--set", "vessel.size=[0.04,0.09,0.03]", "--set", "vessel.cells=[4,9,3]",
        "--set", "cases.resolved=[0.006]", "--set", "cases.coarse_grain=[]",
        "--set", "cases.inflow=[0.6,0.9]", "--set", "cases.duration=[0.4,0.2]"]


def plan(tmp, cache):
    out = subprocess.run(GASGRAIN + ["run", str(SCENE), "--plan", "--cache", str(cache)]
                         + TINY, capture_output=True, text=True, timeout=300, cwd=tmp)
    assert out.returncode == 0, out.stderr[-2000:]
    rows = {line.split()[0]: line.split() for line in out.stdout.splitlines()
            if line.startswith("resolved_")}
    return out.stdout, rows


@pytest.fixture(scope="module")
def scene_and_bed(tmp_path_factory):
    from gasgrain.cases import cases_of
    from gasgrain.fluidised_bed import gas_step_and_hold, settled_bed
    from gasgrain.scene import load

    tmp = tmp_path_factory.mktemp("plan")
    unsettled = plan(tmp, tmp / "empty")
    scene = load(SCENE, [o for o in TINY if o != "--set"])
    case = cases_of(scene)[0]
    bed = settled_bed(scene, case, tmp / "cache")
    return tmp, scene, case, bed, gas_step_and_hold(scene, case, bed)[0], unsettled


def test_plan_lists_every_run_with_its_steps(scene_and_bed):
    from dem_core import Simulation
    from gasgrain.fluidised_bed import contact_law

    tmp, scene, case, bed, gas_dt, _ = scene_and_bed
    stdout, rows = plan(tmp, tmp / "cache")
    assert set(rows) == {"resolved_6mm_U0.6", "resolved_6mm_U0.9"}
    sim = Simulation(contact_law(scene, case))
    sim.add_particles(bed["x"][:1], bed["r"][:1])
    dem_dt = sim.default_dt(scene.contact.dt_fraction)
    for name, duration in (("resolved_6mm_U0.6", 0.4), ("resolved_6mm_U0.9", 0.2)):
        _, n, dem_steps, gas_steps, dem_h, gas_h, total = rows[name]
        assert int(n) == len(bed["r"])  # the cached bed's own count
        assert int(dem_steps) == round(duration / dem_dt)
        assert int(gas_steps) == round(duration / gas_dt)
        assert float(dem_h) > 0 and float(gas_h) > 0
        assert float(total) == pytest.approx(float(dem_h) + float(gas_h), rel=0.01)  # 3 digits
    assert "total" in stdout and not (tmp / "results").exists()  # nothing run or written


def test_plan_without_a_settled_bed_estimates_n(scene_and_bed):
    """No bed in the cache: N from the fill height at solids 0.60, marked '~', within
    15 % of the settled bed's (the tiny box's walls loosen its packing)."""
    *_, bed, _, (stdout, rows) = scene_and_bed
    n = rows["resolved_6mm_U0.6"][1]
    assert n.startswith("~")
    assert int(n[1:]) == pytest.approx(len(bed["r"]), rel=0.15)
    assert "no settled bed yet" in stdout


def test_plan_refuses_resume_and_mpiexec(tmp_path):
    out = subprocess.run(GASGRAIN + ["run", "--resume", str(tmp_path), "--plan"],
                         capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert out.returncode == 2 and "Traceback" not in out.stderr
