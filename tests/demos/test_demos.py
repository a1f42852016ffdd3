"""Every demo (demos/*.py, the literate tutorials indexed in docs/tutorials/README.md)
runs its --quick mode as a user would: in its own interpreter from the repository
root, serially and, where it runs on MPI ranks, under mpiexec -n 2 (with
python -m mpi4py, so an exception on one rank stops them all).

The physics checks and their tolerances live at the end of each demo (asserts,
explained in the text above them); a demo that passes prints "checks passed" and
its figures as 'RESULT {json}'. Here: exit status 0, those two lines, the rank count,
and the files the demo says it writes. Runs whose cost the fast tier cannot carry
are marked slow: equal order's mesh convergence (tests/fem_gas/test_manufactured.py
checks its orders every run), the silo and the vessel demos (tests/gasgrain/test_materials_scene.py couples
the cylinder, a gmsh vessel, serially and on 2 ranks in the fast tier), the
decomposed fluidised-bed study.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEMOS = ROOT / "demos"
MPIEXEC = Path(sys.executable).with_name("mpiexec")
TIMEOUT = 600  # s, per demo run


def run_demo(name: str, ranks: int, *args: str) -> dict:
    """demos/<name>.py with `args`, serially or under mpiexec; returns its RESULT."""
    script = str(DEMOS / f"{name}.py")
    cmd = [sys.executable, script, *args]
    if ranks > 1:
        cmd = [str(MPIEXEC), "-n", str(ranks), sys.executable, "-m", "mpi4py", script, *args]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, cwd=ROOT)
    assert out.returncode == 0, (f"{name} exited with {out.returncode}\n--- stdout\n"
                                 f"{out.stdout[-3000:]}\n--- stderr\n{out.stderr[-3000:]}")
    print(out.stdout[-2000:])
    assert "checks passed" in out.stdout
    lines = [line for line in out.stdout.splitlines() if line.startswith("RESULT ")]
    assert len(lines) == 1, "one RESULT line (rank 0's)"
    return json.loads(lines[0][len("RESULT "):])


slow = pytest.mark.slow

#: (demo, ranks, extra arguments: "{tmp}" stands for the test's temporary folder)
RUNS = [
    pytest.param("falling_particle", 1, ["-o", "{tmp}"], id="falling_particle"),
    pytest.param("settle_bed", 1, ["-o", "{tmp}"], id="settle_bed"),
    pytest.param("mesh_convergence", 1, ["-o", "{tmp}"], id="mesh_convergence"),
    pytest.param("mesh_convergence", 1, ["--discretisation", "equal-order", "-o", "{tmp}"],
                 id="mesh_convergence-equal-order", marks=slow),
    pytest.param("mesh_convergence", 2, ["-o", "{tmp}"], id="mesh_convergence-mpi2"),
    pytest.param("silo_discharge", 1, [], id="silo_discharge", marks=slow),
    pytest.param("sphere_drag", 1, ["-o", "{tmp}"], id="sphere_drag"),
    pytest.param("sphere_drag", 2, ["-o", "{tmp}"], id="sphere_drag-mpi2"),
    pytest.param("cylinder_bed", 1, [], id="cylinder_bed", marks=slow),
    pytest.param("cylinder_bed", 2, [], id="cylinder_bed-mpi2", marks=slow),
    pytest.param("spouted_bed", 1, [], id="spouted_bed", marks=slow),
    pytest.param("spouted_bed", 2, [], id="spouted_bed-mpi2", marks=slow),
    pytest.param("fluidised_bed", 1, ["-o", "{tmp}/out", "--cache", "{tmp}/cache"],
                 id="fluidised_bed"),
    pytest.param("fluidised_bed", 2, ["-o", "{tmp}/out", "--cache", "{tmp}/cache"],
                 id="fluidised_bed-mpi2", marks=slow),
]


@pytest.mark.parametrize("name, ranks, args", RUNS)
def test_demo_quick_mode(name, ranks, args, tmp_path):
    result = run_demo(name, ranks, "--quick", *(a.format(tmp=tmp_path) for a in args))
    if "ranks" in result:
        assert result["ranks"] == ranks
    if name == "falling_particle":
        assert (tmp_path / "falling_particle.png").stat().st_size > 1000
    if name == "settle_bed":
        assert (tmp_path / "packing.json").exists() and (tmp_path / "bed.npz").exists()
    if name == "mesh_convergence":
        stem = "equal-order_hex" if "equal-order" in args else "taylor-hood_hex"
        assert (tmp_path / f"{stem}.png").stat().st_size > 1000
        assert (tmp_path / f"{stem}.json").exists()
    if name == "sphere_drag":
        assert (tmp_path / "sphere_drag.json").exists()
    if name == "fluidised_bed":
        out = tmp_path / "out"
        for file in ("summary.json", "table2.csv", "resolved_6mm.csv", "resolved_6mm.png"):
            assert (out / file).exists(), file


def test_every_demo_is_run():
    """Each demos/*.py has a quick run in RUNS, and an entry in the tutorials' index."""
    run = {p.values[0] for p in RUNS}
    index = (ROOT / "docs" / "tutorials" / "README.md").read_text()
    for script in sorted(DEMOS.glob("*.py")):
        assert script.stem in run, f"{script.name} has no quick run in {__file__}"
        assert f"../../demos/{script.name}" in index, f"{script.name} not in the index"
