"""A short version of the demo's coupled runs on the settled 6 mm bed of the paper.

References (what a 0.06 s run can afford): (1) below lift-off (0.6 m/s) the in-bed
pressure gradient is Ergun's (Eq. 33 with the bulk void fraction of this packing)
within 10 %, as the gas grid is 1.7 particle diameters and the drag law is Di
Felice's, not Ergun's (measured: +0.2 %; +1.5 % with Taylor-Hood), and the bed's
pressure drop per settled height lies below it, by less than 15 % (the loose top
layer; measured -8 % and -10 %); the bed stays put (mean height within 0.2 %;
measured 0.01 %), and its momentum balance closes: the gas drop per height plus the
walls' share (the floor's, mostly) equals the bed weight within 1 % (measured: 0.04 %
and 0.18 %; the buoyancy, rho_g / rho_p = 0.12 %, is left in it). The same with the
Taylor-Hood gas on cells of 3.4 diameters (12k unknowns). (2) At 2.0 m/s, 1.6 x the
Ergun/Eq. 34 lift-off velocity, the bed lifts: its mean height rises by more than 1 %
within 0.06 s (measured 12.8 %), and the gas then carries its weight, what the walls
take and its acceleration: within 0.02 of the weight (measured 0.007). (3) The run
leaves ParaView files and a cross-section picture. (4) The study path writes every
table, figure and run record.
The slow tier's test_fluidised_bed_long.py runs the fluidised bed for 0.6 s.
"""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from gasgrain.analysis import inertia_share
from gasgrain.correlations import ergun_gradient, liftoff_gradient
from gasgrain.cases import cases_of
from gasgrain.fluidised_bed import run_inflow, save_settled, settled_path
from gasgrain.scene import load
from gasgrain.study import run_study
from tests.support.demos import SCENE



@pytest.fixture(scope="module")
def bed(settled_6mm_record):
    return settled_6mm_record


def short_scene(*overrides):
    return load(SCENE, ["cases.duration=0.06", "cases.sample_after=0.03",
                        "cases.resolved=[0.006]", "cases.coarse_grain=[]", *overrides])


@pytest.mark.parametrize("gas", [(), pytest.param(('gas.discretisation="taylor-hood"',
                                                   "vessel.cells=[5,15,5]"), marks=pytest.mark.slow)],
                         ids=["equal-order", "taylor-hood"])
def test_packed_bed_follows_ergun(bed, tmp_path, gas):
    scene = short_scene(*gas)
    (case,) = cases_of(scene)
    r = run_inflow(scene, case, bed, 0.6, tmp_path)
    ergun = ergun_gradient(1 - bed["packing"]["bulk"], 0.6, 0.006, 1.2, 1.8e-5)
    print(f"\n0.6 m/s: in-bed {r.band_mean:.0f}, bed drop {r.mean:.0f} Pa/m, Ergun "
          f"{ergun:.0f}, expansion {r.expansion[-1]:+.4f}, wall {r.wall_s:.1f} s")
    assert r.timing["hold_forces"]  # "auto" on the paper's bed: gas_dt = 0.2 % of tau_p
    assert r.band_mean == pytest.approx(ergun, rel=0.10)
    assert 0.85 * r.band_mean < r.mean < r.band_mean
    assert abs(r.expansion[-1]) < 0.002
    # the bed's momentum balance: gas drop + floor and walls carry the weight (the
    # residual is the buoyancy, rho_g / rho_p = 0.12 %, and the sampling)
    line = liftoff_gradient(1 - bed["packing"]["bulk"], 1000.0, 1.2)
    balance = r.mean / line - np.mean(r.wall_load)
    print(f"   gas {r.mean / line:.4f} + walls {-np.mean(r.wall_load):.4f} of the weight")
    assert balance == pytest.approx(1.0, abs=0.01)
    snap = tmp_path / f"{case.name}_U0.6"
    points = ET.parse(snap / "particles_0001.vtp").getroot().find(".//Piece")  # the end
    assert int(points.get("NumberOfPoints")) == bed["packing"]["n"]
    assert {a.get("Name") for a in points.find("PointData")} >= {"velocity", "gas_force"}
    assert (snap / "sections.png").stat().st_size > 1000
    assert (snap / "gas" / "u.bp").exists()


def test_bed_lifts_well_above_liftoff(bed):
    scene = short_scene()
    (case,) = cases_of(scene)
    r = run_inflow(scene, case, bed, 2.0, None)
    line = liftoff_gradient(1 - bed["packing"]["bulk"], 1000.0, 1.2)
    gas, walls, inertia = r.mean / line, np.mean(r.wall_load), inertia_share(r)
    print(f"\n2.0 m/s: expansion {r.expansion[-1]:+.4f}; of the weight: gas {gas:.4f}, "
          f"walls {walls:+.4f}, inertia {inertia:+.4f}")
    assert r.expansion[-1] > 0.01
    # lifting, the bed is not in balance with its weight: the gas carries it, what the
    # walls take, and its acceleration
    assert gas == pytest.approx(1.0 + walls + inertia, abs=0.02)


@pytest.mark.slow  # the demo's --quick run (tests/demos) checks the main outputs every make test
def test_study_writes_every_output(bed, tmp_path):
    """The whole study path (`gasgrain run`): pool, tables, figures, summary.json."""
    scene = load(SCENE, ["cases.duration=0.02", "cases.sample_after=0.01",
                         "cases.inflow=[0.6, 2.0]", "output.snapshot=false"])
    for case in cases_of(scene):  # the settled 6 mm bed serves both cases
        save_settled(settled_path(scene, case, tmp_path / "cache"), bed)
    summary = run_study(scene, tmp_path / "out", tmp_path / "cache", jobs=2)
    names = [c["case"] for c in summary["cases"]]
    assert names == ["resolved_6mm", "cg_4mm_in_6mm"]
    for name in names:
        assert (tmp_path / "out" / f"{name}.csv").read_text().count("\n") == 3
        assert (tmp_path / "out" / f"{name}.png").stat().st_size > 1000
    assert len(list((tmp_path / "out" / "runs").glob("*.json"))) == 4
    assert summary["table3"][0]["N_f"] == round(1.5 ** 3 * bed["packing"]["n"])
    assert (tmp_path / "out" / "summary.json").exists()
