"""Resume a study folder on every rank, where only rank 0 may read its scene.json.

Usage: [mpiexec -n 2] python tests/support/cases/resume_scene_case.py FOLDER (run by
tests/gasgrain/test_checkpoint_agreement.py). The folder's scene.json is
written (by rank 0) with a value no scene may have, so resume_study stops before any
run; on the other ranks reading the scene fails loudly. Prints RESULT {"errors":
[...]}, each rank's NotAStudyFolder message.
"""

import json
import sys
from pathlib import Path

from mpi4py import MPI

from gasgrain import study

comm = MPI.COMM_WORLD
folder = Path(sys.argv[1])
if comm.rank == 0:
    (folder / "scene.json").write_text(json.dumps({"contact": {"restitution": 2.0}}))
else:
    read_text = Path.read_text

    def read_text_but_the_scene(path, *args, **kwargs):
        if path.name == "scene.json":
            raise RuntimeError(f"rank {comm.rank} read {path}, which rank 0 rewrites")
        return read_text(path, *args, **kwargs)
    Path.read_text = read_text_but_the_scene
comm.barrier()
try:
    study.resume_study(folder, folder / "cache")
    message = "resumed"
except study.NotAStudyFolder as e:
    message = str(e)
errors = comm.allgather(message)
if comm.rank == 0:
    print("RESULT " + json.dumps({"errors": errors}))
