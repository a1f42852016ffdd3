"""Per-rank checkpoints left as a SIGKILL can leave them, read back by every rank.

Usage: [mpiexec -n 2] python tests/support/cases/checkpoint_agreement_case.py FOLDER
SCENARIO (run by tests/gasgrain/test_checkpoint_agreement.py), where
SCENARIO names the steps each rank wrote before the kill (rank: written in order;
a trailing "*" = killed after rotating the newest to .prev and before writing the
next). Prints RESULT {"steps": [...], "tags": [...]} gathered over the ranks, or
{"error": message} when every rank refused.
"""

import json
import sys
from pathlib import Path

import numpy as np
from mpi4py import MPI

from gasgrain import checkpoint

SCENARIOS = {  # per rank: steps written, in order
    "one_apart": [[25, 50], [25]],  # rank 0 wrote step 50, rank 1 was killed before
    "mid_rotation": [[25, 50], [25, 50, "*"]],
    "two_apart": [[25, 50, 75], [25]],  # cannot happen; must be refused, not hang
}

comm = MPI.COMM_WORLD
folder, scenario = Path(sys.argv[1]), SCENARIOS[sys.argv[2]][comm.rank]
path = checkpoint.rank_path(folder, "run", comm)
for step in scenario:
    if step == "*":
        path.replace(checkpoint.previous(path))
    else:
        checkpoint.write_keeping_previous(
            path, {"steps": np.array([step])}, {"tag": f"r{comm.rank}s{step}"})
comm.barrier()
try:
    state, record = checkpoint.read_common(folder, "run", comm)
    result = {"steps": comm.allgather(int(state["steps"][0])),
              "tags": comm.allgather(record["tag"])}
except checkpoint.CheckpointError as e:
    result = {"error": comm.allgather(str(e))}
if comm.rank == 0:
    print("RESULT " + json.dumps(result))
