"""Bed scenes run as a user runs them (`gasgrain run SCENE`): short DEM-only and
coupled runs with their files and balances, the errors only the meshed vessel can
show (exit 2, one line, before the particles move), and in the slow tier the
shipped scenes' quick modes with their physics: the silo's discharge rate in
Beverloo's band, the fluidised cylinder's pressure drop carrying its weight,
serially and on 2 ranks."""

import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from gasgrain.cli import main
from tests.gasgrain.test_bed_scene import SCENES, edit, write
from tests.support.demos import ROOT
from tests.support.processes import MPIEXEC

G = 9.81


def gasgrain_run(scene, out, *sets: str, ranks: int = 1, timeout: float = 600):
    """`gasgrain run` in its own interpreter; returns (summary, probe rows)."""
    cmd = [sys.executable, "-m", "gasgrain.cli", "run", str(scene), "-o", str(out),
           "--cache", str(out.parent / "cache"), *[a for s in sets for a in ("--set", s)]]
    if ranks > 1:
        cmd = [str(MPIEXEC), "-n", str(ranks)] + cmd
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    with (out / "probes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    return json.loads((out / "summary.json").read_text()), rows


def balanced(summary: dict) -> None:
    """Every particle inserted is present or left through an open boundary, in number
    and in mass (to round-off)."""
    left = summary["left"].values()
    assert summary["present"] + sum(v["count"] for v in left) == summary["inserted"]
    mass = summary["present_mass"] + sum(v["mass"] for v in left)
    assert mass == pytest.approx(summary["inserted_mass"], rel=1e-12)


def test_dem_only_silo_without_the_gas_stack(tmp_path, capsys):
    """The silo's quick mode, cut to 0.15 s of discharge, in an interpreter that
    then reports whether any module of the gas stack was loaded; run again, it starts
    from the settled bed the first run kept, is interrupted once it has written its
    first checkpoint, at 0.05 s (Ctrl-C: one line, no traceback), and resumed from
    its last, and its series is the same to the digit."""
    out = tmp_path / "silo"
    code = ("import sys; from gasgrain.cli import main; "
            f"rc = main(['run', {str(SCENES / 'silo.toml')!r}, '-o', {str(out)!r}, '--set', "
            f"'quick=true', '--set', 'run.duration=0.15', '--set', "
            f"'output.checkpoint_every=0.05', '--cache', {str(tmp_path / 'c')!r}]); "
            "print('GAS', any(m.split('.')[0] in ('dolfinx', 'petsc4py', 'fem_gas', 'ufl') "
            "for m in sys.modules)); sys.exit(rc)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "GAS False" in done.stdout
    summary = json.loads((out / "summary.json").read_text())
    balanced(summary)
    assert summary["settled"] and summary["left"]["orifice"]["count"] > 20
    with (out / "probes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["time", "discharged_kg", "particles", "fill_height_m"]
    discharged = [float(r["discharged_kg"]) for r in rows]
    assert discharged[0] == 0 and all(b >= a for a, b in zip(discharged, discharged[1:]))
    assert len(rows) == 16  # t = 0, 0.01, ..., 0.15
    assert (out / "particles.pvd").is_file() and (out / "particles_0001.vtp").is_file()
    assert (out / "sections.png").is_file() and (out / "probes.png").is_file()
    assert json.loads((out / "scene.json").read_text())["species"][0]["count"] == 900
    assert not list(out.glob("run.ckpt*"))  # a finished run keeps no checkpoint
    assert main(["run", "--resume", str(out)]) == 0
    assert "nothing to resume" in capsys.readouterr().err
    assert summary["from_cache"] is None
    again = tmp_path / "again"
    code, err = killed_after_checkpoint(
        [sys.executable, "-m", "gasgrain.cli", "run", str(SCENES / "silo.toml"), "-o",
         str(again), "--cache", str(tmp_path / "c"), "--set", "quick=true", "--set",
         "run.duration=0.15", "--set", "output.checkpoint_every=0.05"],
        [again / "run.ckpt.npz"], sig=signal.SIGINT)  # Ctrl-C, 0.1 s before the end
    assert code == 130 and "interrupted" in err and "Traceback" not in err, err
    assert not (again / "summary.json").exists()
    broken = tmp_path / "broken"  # a damaged checkpoint, a scene.json without its tables
    shutil.copytree(again, broken)
    (broken / "run.ckpt.npz").write_bytes(b"not a checkpoint")
    capsys.readouterr()
    assert main(["run", "--resume", str(broken)]) == 2
    assert "cannot be read" in capsys.readouterr().err
    kept = json.loads((broken / "scene.json").read_text())
    (broken / "scene.json").write_text(json.dumps({k: v for k, v in kept.items() if k != "source"}))
    assert main(["run", "--resume", str(broken)]) == 2
    assert "run the scene again" in capsys.readouterr().err
    assert main(["run", "--resume", str(again)]) == 0
    assert "resumed from its checkpoint at t = 0." in capsys.readouterr().out
    assert json.loads((again / "summary.json").read_text())["from_cache"]
    assert (again / "probes.csv").read_text() == (out / "probes.csv").read_text()


def killed_after_checkpoint(cmd: list[str], checkpoints: list[Path], timeout: float = 300,
                            sig=signal.SIGKILL) -> tuple[int, str]:
    """Run cmd and send `sig` as soon as every one of `checkpoints` exists (SIGKILL to
    its whole process group: mpiexec and its ranks; another signal to cmd's process);
    returns (its exit code, its stderr)."""
    # SIGINT as at a terminal: a shell's background job (make test &) ignores it, and
    # its children would inherit that
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    start = time.monotonic()
    while not all(p.exists() for p in checkpoints):
        assert proc.poll() is None, proc.stderr.read().decode()[-3000:]
        assert time.monotonic() - start < timeout
        time.sleep(0.02)
    if sig == signal.SIGKILL:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err.decode()


def test_a_bed_in_a_geo_script(tmp_path):
    """A vessel given as a gmsh .geo script is meshed into the run folder and run."""
    from tests.gasgrain.test_bed_scene import geo_scene

    summary, rows = gasgrain_run(write(tmp_path, geo_scene(tmp_path)), tmp_path / "out")
    balanced(summary)
    assert summary["present"] == 200 and (tmp_path / "out" / "vessel.msh").is_file()
    assert 0.004 < float(rows[-1]["top_m"]) < 0.02


def small_cylinder(tmp_path, **changes):
    raw = tomllib.loads((SCENES / "cylinder_bed.toml").read_text())
    raw = edit(raw, "species.0.count", 600)
    for path, value in changes.items():
        raw = edit(raw, path.replace("__", "."), value)
    return write(tmp_path, raw)


def test_a_short_coupled_bed(tmp_path):
    """600 beads in the cylinder, the gas ramped to 1.6 m/s over 50 ms and held to
    80 ms. The gas leaving the top is the gas entering the base to 0.1 % (the flow is
    incompressible; equal order conserves mass weakly), and the gas up through a plane
    at 0.1 m (above the bed: no d_t eps between it and the top) is the outflow to the
    solve's tolerance (measured to 9 digits): that probe counts the flux the continuity
    equation conserves through the layer of cells the plane cuts. The pressure drop
    between planes 10 um inside the inlet and the outlet is the groups' within 0.5 %
    (measured -0.07 %: the planes' area mean is sampled on a 100 x 100 grid across the
    section, the groups' integrated over their facets), and the drop between planes at
    15 and 85 % of the settled bed's height (bed_fractions) a part of it. The inflow is U times the
    inlet's meshed area to the solve's tolerance: the inlet sets the superficial
    velocity, the unknown, at its nodes (measured to 6 digits). The pressure
    drop is NaN before the gas is on only."""
    from gasgrain.bed.geometry import VesselGeometry

    raw = tomllib.loads(small_cylinder(tmp_path, run__duration=0.08).read_text())
    raw["probes"].append({"name": "gas_in_m3_s", "kind": "gas_flow", "boundary": "inlet"})
    raw["probes"].append({"name": "gas_up_m3_s", "kind": "gas_flow", "heights": [0.1]})
    raw["probes"].append({"name": "drop_planes_Pa", "kind": "pressure_drop",
                          "heights": [0.00001, 0.14999]})
    raw["probes"].append({"name": "in_bed_Pa", "kind": "pressure_drop",
                          "bed_fractions": [0.15, 0.85]})
    raw["output"] = {"gas_every": 0.04}
    summary, rows = gasgrain_run(write(tmp_path, raw), tmp_path / "out")
    balanced(summary)
    assert (tmp_path / "out" / "gas" / "u.bp").is_dir() and (tmp_path / "out" / "probes.png").is_file()
    area = VesselGeometry(tmp_path / "out" / "vessel.msh").plane("inlet")[2]
    flow_out, flow_in = float(rows[-1]["gas_out_m3_s"]), -float(rows[-1]["gas_in_m3_s"])
    print(f"in {flow_in:.6g}, out {flow_out:.6g}, U A {1.6 * area:.6g} m^3/s")
    last = {k: float(v) for k, v in rows[-1].items()}
    assert last["gas_up_m3_s"] == pytest.approx(flow_out, rel=1e-6)
    assert last["drop_planes_Pa"] == pytest.approx(last["pressure_drop_Pa"], rel=5e-3)
    assert 0 < last["in_bed_Pa"] < last["pressure_drop_Pa"]  # a part of the bed's drop
    assert flow_out == pytest.approx(flow_in, rel=1e-3)
    assert flow_in == pytest.approx(1.6 * area, rel=1e-6)
    drops = [float(r["pressure_drop_Pa"]) for r in rows]
    assert math.isnan(drops[0]) and all(math.isfinite(d) for d in drops[1:])


def test_a_coupled_bed_on_cells_finer_than_its_beads(tmp_path):
    """The short coupled cylinder meshed at 4 mm (one bead diameter, below the 4.4 mm
    contact cut-off that centroid deposition needs), the exchange smoothed over one
    diameter, on 2 ranks: it runs, every bead present, and the gas leaving the top is
    the gas entering the base to 0.1 % (as on the 12 mm cells). The plane probes,
    their sections cut by both ranks' cells, read as serially: the flow up through
    0.1 m is the outflow to the solve's tolerance, the drop between planes next to
    the inlet and the outlet the groups' within 0.5 %, the in-bed drop a part of it."""
    raw = tomllib.loads(small_cylinder(tmp_path, run__duration=0.06,
                                       vessel__parameters__h=0.004).read_text())
    raw["gas"]["filter_diameters"] = 1.0
    raw["probes"].append({"name": "gas_in_m3_s", "kind": "gas_flow", "boundary": "inlet"})
    raw["probes"].append({"name": "gas_up_m3_s", "kind": "gas_flow", "heights": [0.1]})
    raw["probes"].append({"name": "drop_planes_Pa", "kind": "pressure_drop",
                          "heights": [0.00001, 0.14999]})
    raw["probes"].append({"name": "in_bed_Pa", "kind": "pressure_drop",
                          "bed_fractions": [0.15, 0.85]})
    summary, rows = gasgrain_run(write(tmp_path, raw), tmp_path / "out", ranks=2)
    balanced(summary)
    assert summary["ranks"] == 2 and summary["present"] == summary["inserted"] == 600
    flow_out, flow_in = float(rows[-1]["gas_out_m3_s"]), -float(rows[-1]["gas_in_m3_s"])
    assert flow_in > 0 and flow_out == pytest.approx(flow_in, rel=1e-3)
    last = {k: float(v) for k, v in rows[-1].items()}
    assert last["gas_up_m3_s"] == pytest.approx(flow_out, rel=1e-6)
    assert last["drop_planes_Pa"] == pytest.approx(last["pressure_drop_Pa"], rel=5e-3)
    assert 0 < last["in_bed_Pa"] < last["pressure_drop_Pa"]


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_a_coupled_bed_resumes_from_its_checkpoint(tmp_path, ranks):
    """The short coupled cylinder (gas on from the start, 80 ms) killed once it has
    written its checkpoint at 40 ms and resumed from it: serially its series is the
    uninterrupted run's to the digit (the coupled state is restored bit for bit); on
    2 ranks (where runs are not bit-reproducible), repartitioned whenever the fuller
    rank holds over 1 % more than the mean, every bead is kept and the series has every
    sample, its gas flow through the top within 1 % of the serial run's."""
    raw = tomllib.loads(small_cylinder(tmp_path, run__duration=0.08).read_text())
    raw["output"] = {"checkpoint_every": 0.04}
    if ranks > 1:  # repartitioned too: the resumed run is cut where the killed one was
        raw["run"]["rebalance_above"] = 1.01
    scene = write(tmp_path, raw)
    whole, rows = gasgrain_run(scene, tmp_path / "whole")
    out = tmp_path / "resumed"
    mpi = [str(MPIEXEC), "-n", str(ranks)] if ranks > 1 else []
    killed_after_checkpoint(mpi + [sys.executable, "-m", "gasgrain.cli", "run", str(scene),
                                   "-o", str(out), "--cache", str(tmp_path / "cache")],
                            [out / "run.ckpt.npz"] if ranks == 1 else
                            [out / f"run.ckpt.rank{r}of2.npz" for r in range(2)])
    done = subprocess.run(mpi + [sys.executable, "-m", "gasgrain.cli", "run", "--resume",
                                 str(out), "--cache", str(tmp_path / "cache")],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "resumed from its checkpoint at t = 0.04 s" in done.stdout
    summary = json.loads((out / "summary.json").read_text())
    balanced(summary)
    assert (out / "gas" / "u.bp").is_dir() and list(out.glob("gas_to_*"))
    with (out / "probes.csv").open() as fh:
        again = list(csv.DictReader(fh))
    if ranks == 1:
        assert (out / "probes.csv").read_text() == (tmp_path / "whole" / "probes.csv").read_text()
    else:
        assert summary["rebalances"] >= 1
        assert [r["time"] for r in again] == [r["time"] for r in rows]
        assert float(again[-1]["gas_out_m3_s"]) == pytest.approx(float(rows[-1]["gas_out_m3_s"]),
                                                                 rel=0.01)


@pytest.mark.slow
def test_a_coupled_bed_repartitioned_keeps_its_gas(tmp_path):
    """The short coupled cylinder on 2 ranks, cut afresh whenever the fuller rank
    holds over 1 % more than the mean (9 times in 0.1 s), against the same run never
    cut: the gas's fields move with the cut (fem_gas.transfer), so the pressure drop
    over the second half agrees within 0.1 % and the gas flow out within 0.01 %
    (measured: 34.1307 and 34.1309 Pa; the flow to 6 digits); every bead is kept."""
    sets = ("quick=true", "species.0.count=600", "run.duration=0.1")
    cut, _ = gasgrain_run(SCENES / "cylinder_bed.toml", tmp_path / "cut", *sets,
                          "run.rebalance_above=1.01", ranks=2)
    kept, _ = gasgrain_run(SCENES / "cylinder_bed.toml", tmp_path / "kept", *sets, ranks=2)
    balanced(cut)
    assert cut["rebalances"] >= 1 and kept["rebalances"] == 0
    mean = lambda s, p: s["probes"][p]["mean_second_half"]  # noqa: E731
    assert mean(cut, "pressure_drop_Pa") == pytest.approx(mean(kept, "pressure_drop_Pa"),
                                                          rel=1e-3)
    assert mean(cut, "gas_out_m3_s") == pytest.approx(mean(kept, "gas_out_m3_s"), rel=1e-4)


def test_a_parabolic_inlet_along_a_slanted_direction(tmp_path):
    """The short coupled cylinder with its inlet's gas entering along (1, 2, 0), 26.6
    degrees off the normal, with a parabolic profile: the gas that comes in is
    U cos(26.6) times the inlet's area to the solve's tolerance (the inlet sets the
    superficial velocity at its nodes, and the profile is scaled by the mean of its
    linear interpolant over the inlet; measured to 6 digits), and leaves through the
    top as much, to 0.1 %."""
    from gasgrain.bed.geometry import VesselGeometry

    raw = tomllib.loads(small_cylinder(tmp_path, run__duration=0.06, species__0__count=300,
                                       boundaries__0__profile="parabolic",
                                       boundaries__0__direction=[1.0, 2.0, 0.0]).read_text())
    raw["probes"].append({"name": "gas_in_m3_s", "kind": "gas_flow", "boundary": "inlet"})
    summary, rows = gasgrain_run(write(tmp_path, raw), tmp_path / "out")
    area = VesselGeometry(tmp_path / "out" / "vessel.msh").plane("inlet")[2]
    flow_in, flow_out = -float(rows[-1]["gas_in_m3_s"]), float(rows[-1]["gas_out_m3_s"])
    assert flow_in == pytest.approx(1.6 * 2 / math.sqrt(5) * area, rel=1e-6)
    assert flow_out == pytest.approx(flow_in, rel=1e-3)


def test_a_rain_fill_to_a_height(tmp_path):
    """The quick silo rained full to 30 mm (fill.height) from a region below 60 mm, with
    beads of 5 and 6 mm whose counts, 1 and 3, give their shares by number. The rain
    counts out the particles the bed needs at the packing of its part at rest, so the
    settled top (the bed_height probe) misses the height only by how well that packing
    is read: within half a bead, the roughness of a rained top (measured: +0.45 mm).
    The shares follow the draw: the large beads' number share within four binomial
    deviations of 3/4. Every bead drawn but not needed is left out of the counts."""
    raw = tomllib.loads((SCENES / "silo.toml").read_text())
    raw["fill"] = {"method": "rain", "height": 0.03, "region_lo": [-0.035, 0.0, -0.035],
                   "region_hi": [0.035, 0.06, 0.035]}
    raw["species"].append({"name": "large", "diameter": 0.006, "density": 1000.0, "count": 3})
    summary, rows = gasgrain_run(write(tmp_path, raw), tmp_path / "out", "quick=true",
                                 "species.0.count=1", "run.duration=0.01")
    balanced(summary)
    assert float(rows[0]["fill_height_m"]) == pytest.approx(0.03, abs=0.5 * 0.006)
    n, large = summary["inserted"], summary["species"]["large"]
    assert abs(large / n - 0.75) < 4 * math.sqrt(0.75 * 0.25 / n), (large, n)


@pytest.mark.parametrize("change, words", [
    ({"fill__region_lo": [0.5, 0.5, 0.5], "fill__region_hi": [0.6, 0.6, 0.6]},
     ["fill region", "lies outside the vessel"]),
    ({"species__0__count": 100000}, ["lattice sites", "for 100000 particles"]),
    ({"vessel__parameters__h": 0.004}, ["smallest gas cell edge", "below the contact cut-off",
                                        "gas.filter_diameters = 1 to 2"]),
    ({"boundaries__2__particles": "open"}, ["'walls' is not flat"]),
    ({"fill__method": "rain", "fill__height": 0.2}, ["fill.height = 0.2",
                                                     "give a height between"]),
    ({"boundaries__0__direction": [1.0, -0.1, 0.0]}, ["boundary 'inlet': direction = "
                                                       "[1.0, -0.1, 0.0]", "does not point"]),
    ({"probes__0__between": [], "probes__0__heights": [0.0, 0.5]},
     ["probes[0] (pressure_drop_Pa): heights = [0.0, 0.5]", "does not cut the vessel"]),
], ids=["region", "count", "cells", "open-wall", "height", "direction", "plane"])
def test_errors_found_when_the_vessel_is_meshed(tmp_path, capsys, change, words):
    rc = main(["run", str(small_cylinder(tmp_path, **change)), "-o", str(tmp_path / "o"),
               "--cache", str(tmp_path / "c")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "\n" not in err, err
    for w in words:
        assert w in err, err
    assert not (tmp_path / "o" / "probes.csv").exists()  # refused before any run


def discharge_rate(rows: list[dict], window) -> float:
    """The slope of the discharged mass [kg/s], least squares over the rows where
    window(times, masses) holds."""
    t = np.array([float(r["time"]) for r in rows])
    m = np.array([float(r["discharged_kg"]) for r in rows])
    keep = window(t, m)
    return float(np.polyfit(t[keep], m[keep], 1)[0])


@pytest.mark.slow
def test_silo_discharge_against_beverloo(tmp_path):
    """The quick silo (900 beads of 5 mm, orifice 30 mm): the rate over 20-60 % of the
    fill gone lies in Beverloo's band W = C rho_b sqrt(g) (D_o - k d)^2.5, C over the
    0.55-0.65 of data sets, k over 1.4-2.9 (Nedderman 1992; the band is wide: the law
    fixes the scaling, not the digits), with rho_b the settled fill's bulk density."""
    summary, rows = gasgrain_run(SCENES / "silo.toml", tmp_path / "silo", "quick=true")
    balanced(summary)
    total = summary["inserted_mass"]
    rate = discharge_rate(rows, lambda t, m: (m >= 0.2 * total) & (m <= 0.6 * total))
    radius, d, d_o = 0.035, 0.005, 0.030
    rho_b = total / (math.pi * radius ** 2 * float(rows[0]["fill_height_m"]))
    lo = 0.55 * rho_b * math.sqrt(G) * (d_o - 2.9 * d) ** 2.5
    hi = 0.65 * rho_b * math.sqrt(G) * (d_o - 1.4 * d) ** 2.5
    print(f"rate {rate * 1e3:.1f} g/s, Beverloo {lo * 1e3:.1f} ... {hi * 1e3:.1f} g/s")
    assert lo <= rate <= hi


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_fluidised_cylinder_carries_its_weight(tmp_path, ranks):
    """The quick cylinder (2,100 beads of 4 mm, 1.6 m/s: ~1.5x the Ergun lift-off):
    over the second half of its 0.45 s, the pressure drop less the gas column's weight
    carries the bed's weight per inlet area within 15 %, the tolerance of the same
    column in demos/cylinder_bed.py and for its reasons: the narrow bed slugs and its
    wall carries part of the weight by friction (Janssen: about 9 % of a static bed
    of this height and width at the walls' friction of 0.1). Measured 0.899 serially
    and 0.894 on 2 ranks; over the second half of 1.05 s, 0.879."""
    from gasgrain.bed.geometry import VesselGeometry

    out = tmp_path / "cyl"
    summary, rows = gasgrain_run(SCENES / "cylinder_bed.toml", out, "quick=true", ranks=ranks)
    balanced(summary)
    area = VesselGeometry(out / "vessel.msh").plane("inlet")[2]
    drop = summary["probes"]["pressure_drop_Pa"]["mean_second_half"] - 1.2 * G * 0.15
    ratio = drop * area / (summary["inserted_mass"] * G)
    print(f"{ranks} rank(s): pressure drop x area / weight = {ratio:.3f}")
    assert abs(ratio - 1.0) < 0.15
    assert summary["ranks"] == ranks


@pytest.mark.slow
def test_silo_on_two_ranks(tmp_path):
    """The quick silo decomposed over 2 ranks on its own mesh, whose cells at the
    orifice are smaller than the beads: no particle lost between the ranks, and more
    than a third of the fill discharged (measured 527 of 900; 522 serially)."""
    summary, _ = gasgrain_run(SCENES / "silo.toml", tmp_path / "silo", "quick=true", ranks=2)
    balanced(summary)
    assert summary["left"]["orifice"]["count"] > summary["inserted"] / 3
    assert summary["imbalance"] < 1.5


def test_a_rain_fill_in_a_cylinder(tmp_path):
    """The paper's fill in a cylinder: 700 beads of 4 mm released in layers from the
    top of a 40 mm deep fill region, all in and at rest (rms speed below 2 cm/s)
    before the run; the bed's top below the release height and about where 700 beads
    at the random-packing fraction 0.6 reach (15 mm), within a layer."""
    raw = tomllib.loads(small_cylinder(tmp_path, species__0__count=700).read_text())
    raw["fill"] = {"method": "rain", "region_lo": [-0.03, 0.0, -0.03],
                   "region_hi": [0.03, 0.04, 0.03]}
    raw["settle"] = {"max_time": 0.5}
    raw.pop("gas")
    raw["boundaries"] = [{"group": g} for g in ("inlet", "outlet", "walls")]
    raw["probes"] = [{"name": "top", "kind": "bed_height"}]
    raw["run"] = {"duration": 0.01}
    summary, rows = gasgrain_run(write(tmp_path, raw), tmp_path / "out")
    balanced(summary)
    assert summary["present"] == 700 and summary["settled"]
    top = float(rows[0]["top"])
    expected = 700 * math.pi / 6 * 0.004 ** 3 / 0.6 / (math.pi * 0.03 ** 2)
    assert top < 0.04 and abs(top - expected) < 0.004, (top, expected)


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_spouted_bed_spouts(tmp_path, ranks):
    """The quick spouted bed at 1.3 x Mathur and Epstein's minimum spouting velocity:
    over the last half of its 0.2 s the core above the jet rises while the annulus
    sinks (the signature of spouting), and a fountain throws beads above the settled
    bed. On 2 ranks the slabs are cut at the particles' quantiles: at most 15 % more
    particles on one rank than the mean after settling."""
    summary, rows = gasgrain_run(SCENES / "spouted_bed.toml", tmp_path / "sp", "quick=true",
                                 ranks=ranks)
    balanced(summary)
    half = [r for r in rows if float(r["time"]) >= 0.1]
    core = np.mean([float(r["spout_rise_m_s"]) for r in half])
    annulus = np.mean([float(r["annulus_rise_m_s"]) for r in half])
    top = max(float(r["fountain_m"]) for r in half)
    print(f"{ranks} rank(s): core {core:+.3f}, annulus {annulus:+.3f} m/s, top {top:.3f} m "
          f"(settled {float(rows[0]['fountain_m']):.3f}), imbalance "
          f"{summary['imbalance_settled']:.3f} / {summary['imbalance']:.3f}")
    assert core > 0 > annulus and core - annulus > 0.1
    assert top > float(rows[0]["fountain_m"]) + 0.01
    if ranks > 1:
        assert summary["imbalance_settled"] <= 1.15


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_polydisperse_bed_segregates(tmp_path, ranks):
    """250 heavy 4 mm and 3000 light 3 mm beads, mixed at random by the rain fill,
    fluidised at 1.5 m/s (between the species' Wen and Yu minimum fluidisation
    velocities, ~1.7 and ~0.85 m/s): after 0.6 s the heavy beads lie lower than the
    light ones by 5 mm more than at the start (measured: 1.4 -> 13.1 mm serially, 1.5 ->
    13.8 mm on 2 ranks), and Lacey's index has fallen from its random start by more than
    0.05 (measured 0.991 -> 0.934 serially, 0.986 -> 0.926 on 2 ranks)."""
    summary, rows = gasgrain_run(SCENES / "polydisperse_bed.toml", tmp_path / "pd", "quick=true",
                                 ranks=ranks)
    balanced(summary)
    first, last = rows[0], rows[-1]
    m0, m1 = float(first["mixing_index"]), float(last["mixing_index"])
    gap0 = float(first["flotsam_height_m"]) - float(first["jetsam_height_m"])
    gap1 = float(last["flotsam_height_m"]) - float(last["jetsam_height_m"])
    print(f"mixing index {m0:.3f} -> {m1:.3f}; flotsam above jetsam by {gap0 * 1e3:.1f} -> "
          f"{gap1 * 1e3:.1f} mm")
    assert m1 < m0 - 0.05 and gap1 > gap0 + 0.005


@pytest.mark.slow
def test_gas_coupled_hopper_discharges_alike_on_two_ranks(tmp_path):
    """The hopper's quick fill as a coarse grain of s = 2 (1,194 beads of 4 mm for 2 mm
    ones), draining through its orifice with the gas solved, serially and on 2 ranks:
    every bead is present or counted out; the second half's discharge rate is the same
    on both within 10 % (a decomposed run is not bit-identical to the serial one; the
    two measured 59.7 and 58.8 g/s); the gas leaves through the orifice with the beads
    (its mean outflow over the second half is positive: the beads drag it along)."""
    sets = ("quick=true", "species.0.diameter=0.004", "species.0.coarse_grain=2")
    rates = []
    for ranks in (1, 2):
        summary, rows = gasgrain_run(SCENES / "hopper_gas.toml", tmp_path / f"h{ranks}", *sets,
                                     ranks=ranks)
        balanced(summary)
        assert summary["left"]["orifice"]["count"] > summary["inserted"] / 4
        assert summary["probes"]["air_out_m3_s"]["mean_second_half"] > 0
        rates.append(discharge_rate(rows, lambda t, m: t >= 0.125))
    print(f"discharge {rates[0] * 1e3:.1f} g/s serially, {rates[1] * 1e3:.1f} g/s on 2 ranks")
    assert rates[1] == pytest.approx(rates[0], rel=0.10)


def test_a_sweep_of_the_silo_resumes(tmp_path, capsys):
    """Two runs of the quick silo (400 beads), its orifice opened at once and 50 ms later: the
    second run starts from the bed the first settled (one settling), the later opening
    has discharged less by 0.1 s, sweep.csv holds both; with one run's summary gone,
    --resume runs that one again, alone, to the same figures."""
    raw = tomllib.loads((SCENES / "silo.toml").read_text())
    raw["sweep"] = {"boundaries.0.open_at": [0.0, 0.05]}
    raw["quick"]["run"] = {"duration": 0.1}
    raw["quick"]["species"] = [{"diameter": 0.005, "count": 400}]
    scene, out = write(tmp_path, raw), tmp_path / "sweep"
    args = ["run", str(scene), "-o", str(out), "--cache", str(tmp_path / "c"), "--set", "quick=true"]
    assert main(args) == 0
    with (out / "sweep.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["boundaries.0.open_at"] for r in rows] == ["0.0", "0.05"]
    late, early = (json.loads((out / r["run"] / "summary.json").read_text()) for r in rows[::-1])
    assert early["from_cache"] is None and late["from_cache"]  # settled once
    assert 0 < late["left"]["orifice"]["count"] < early["left"]["orifice"]["count"]
    (out / rows[1]["run"] / "summary.json").unlink()
    capsys.readouterr()
    assert main(["run", "--resume", str(out), "--cache", str(tmp_path / "c")]) == 0
    assert "2 runs, 1 of them done before" in capsys.readouterr().out
    again = json.loads((out / rows[1]["run"] / "summary.json").read_text())
    assert again["left"] == late["left"]


def test_a_silo_on_two_ranks_keeps_its_particles(tmp_path):
    """The quick silo cut to 400 beads and 0.1 s, decomposed over 2 ranks (cells
    coarsened to the contact cut-off): every particle present or counted at the
    orifice, and some discharged; run again from the settled bed it kept, the same
    discharge to the particle; run a third time, repartitioned whenever the fuller rank
    holds over 1 % more than the mean, still every particle present or counted."""
    coarse = "vessel.parameters={radius = 0.035, height = 0.1, orifice_radius = 0.015, " \
             "h = 0.02, orifice_h = 0.02}"
    sets = ("quick=true", coarse, "species.0.count=400", "run.duration=0.1")
    summary, _ = gasgrain_run(SCENES / "silo.toml", tmp_path / "a", *sets, ranks=2)
    balanced(summary)
    assert summary["ranks"] == 2 and summary["left"]["orifice"]["count"] > 0
    again, _ = gasgrain_run(SCENES / "silo.toml", tmp_path / "b", *sets, ranks=2)
    assert again["from_cache"] and again["left"] == summary["left"]
    moved, _ = gasgrain_run(SCENES / "silo.toml", tmp_path / "c", *sets,
                            "run.rebalance_above=1.01", ranks=2)
    balanced(moved)
    assert moved["rebalances"] >= 1 and moved["left"]["orifice"]["count"] > 0
