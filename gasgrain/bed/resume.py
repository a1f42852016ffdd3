"""A bed run's schedule and its checkpoints: where the run stands (the next sample,
snapshot, gas file and checkpoint, the boundaries opened, whether the gas is on) and,
every output.checkpoint_every seconds of the run, everything it needs to go on
(gasgrain.checkpoint, one file per rank): the particles with their springs and forces
(dem_core.state) or the coupled state (coupling.CoupledSimulation.capture_state), the
probes' rows, the open boundaries' tallies and the settled bed's picture. A run that
finds a checkpoint in its folder goes on from it; serially it then computes the same
digits as the run it was taken from."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from dem_core import state as dem_state
from gasgrain import checkpoint

#: The checkpoint files' name in the run folder (run.ckpt.npz; per rank under mpiexec).
NAME = "run"
#: The settled bed's picture (sections.png's first panel), kept in rank 0's checkpoint.
FRAME = ("x", "r", "species", "rise")


@dataclass
class Timeline:
    """Where a run stands, in the run's own time tau (0 when the settled bed starts)."""

    t0: float                   # the simulation's clock at tau = 0
    next_sample: float
    next_snapshot: float
    next_gas: float             # the gas's next ParaView frame
    next_checkpoint: float
    report: float               # the next progress line
    opened: list = field(default_factory=list)       # open boundaries opened so far
    snapshots: list = field(default_factory=list)    # (tau, file) of particles.pvd
    wall_s: float = 0.0         # wall time of the run before this process took it on
    cpu_s: float = 0.0          # this rank's CPU time of the run before this process
    rebalances: int = 0         # repartitions so far (gasgrain.bed.rebalance)
    balanced: float = 1.0       # the imbalance the last repartition reached

    @classmethod
    def start(cls, scene, t0: float) -> "Timeline":
        o = scene.output
        return cls(t0=t0, next_sample=0.0, next_snapshot=o.particles_every or math.inf,
                   next_gas=scene.gas.start if scene.gas is not None else math.inf,
                   next_checkpoint=o.checkpoint_every or math.inf,
                   report=scene.run.duration / 10)


def save(run, line: Timeline, series, settling: dict) -> None:
    """Every rank's checkpoint of `run` (a gasgrain.bed.run.BedRun; collective)."""
    state = (run.coupled.capture_state() if run.coupled is not None
             else dem_state.capture(run.sim))
    if run.comm.rank == 0 and run.frames:  # (none with output.paraview = false)
        state.update({f"frame_{k}": np.asarray(run.frames[0][k]) for k in FRAME})
        if run.slab_load is not None:  # the positions the slabs were last cut at
            state["slab_load"] = run.slab_load
    record = {"timeline": {**dataclasses.asdict(line), "wall_s": run.wall_s(line),
                           "cpu_s": run.cpu_s(line)},
              "gas_on": run.coupled is not None, "rows": series.rows,
              "walls_window": series.walls_window,
              "gas_timing": run.gas_timing() if run.coupled is not None else None,
              "left_mass": run.outlets.mass, "left_count": run.outlets.count,
              "settling": settling}
    checkpoint.write_keeping_previous(checkpoint.rank_path(run.out, NAME, run.comm), state,
                                      record)


def restored_timeline(record: dict) -> Timeline:
    line = Timeline(**record["timeline"])
    line.snapshots = [tuple(e) for e in line.snapshots]
    return line


def frame_of(state: dict) -> dict:
    """The settled bed's picture kept in rank 0's checkpoint."""
    return {**{k: state[f"frame_{k}"] for k in FRAME}, "t": 0.0}
