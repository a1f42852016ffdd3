"""Two materials under Hertz-Mindlin with EPSD rolling in a gmsh vessel: the cylinder
of demos/cylinder_bed.py (steel walls), glass and polymer spheres in turn, settled
(DEM only) and then fluidised for a few gas steps (coupled), serially or under
mpiexec. Run by tests/gasgrain/test_materials_scene.py. Prints RESULT {"n", "n_end",
"materials", "migrated", "ranks", "gas_steps"}."""

import json
import tempfile
from pathlib import Path

import numpy as np
from mpi4py import MPI

from gasgrain.vessel_bed import couple, fill, vessel
from meshes import cylinder_bed
from two_materials import TWO_MATERIALS_HERTZ

D, R, H, CELL = 0.004, 0.03, 0.15, 0.012
comm = MPI.COMM_WORLD
with tempfile.TemporaryDirectory() as tmp:
    path = Path(comm.bcast(tmp if comm.rank == 0 else None)) / "cylinder.msh"
    gas_mesh, walls = vessel(cylinder_bed, path, comm, radius=R, height=H, h=CELL)
    comm.Barrier()
sim = fill(gas_mesh, walls, lambda x, r: np.hypot(x[:, 0], x[:, 2]) < R - r,
           (-R, 0.0, -R), (R, 0.04, R), D, settle_s=0.05, contact=TWO_MATERIALS_HERTZ,
           materials=["glass", "polymer"])
n = sim.global_count()
run = couple(sim, gas_mesh, 1.0)
for _ in range(5):
    run.step()
materials = np.concatenate(comm.allgather(sim.materials))
result = {"n": n, "n_end": sim.global_count(), "ranks": comm.size,
          "materials": np.bincount(materials, minlength=3).tolist(),
          "migrated": comm.allreduce(sim.migrated), "gas_steps": 5}
if comm.rank == 0:
    print("RESULT " + json.dumps(result))
