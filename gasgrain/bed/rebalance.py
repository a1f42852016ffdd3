"""Repartitioning a decomposed bed run as its load moves. When, at a sample, the
fullest rank holds more than run.rebalance_above times the mean number of particles
per rank, the vessel's mesh is cut afresh in slabs at the quantiles of the particles'
current positions and the run goes on on the new partition: the particles with their
springs, forces and gas state (dem_core.state), with gas the gas's fields
(fem_gas.transfer) and the coupling's counters. Nothing is lost or added; the run is
the one a checkpoint would continue, on other slabs. Slabs of whole cells cannot share
out the particles finer than a cell's worth: a cut is not repeated until the
imbalance has grown AGAIN times beyond the one the last cut reached."""

from __future__ import annotations

import numpy as np

from dem_core.state import PER_PARTICLE

#: Growth of the imbalance over the last cut's that calls for another cut.
AGAIN = 1.02
#: Per-particle keys of a coupled state beside the DEM's (coupling.CoupledSimulation).
COUPLING_ROWS = ("coupling_cells", "coupling_drag")


def imbalance(sim, comm) -> float:
    """max / mean particles per rank (1: even)."""
    per_rank = comm.allgather(sim.n_particles)
    return max(per_rank) / max(float(np.mean(per_rank)), 1e-300)


def gathered(state: dict, comm, skip=()) -> dict:
    """A captured state of all ranks but its keys `skip` (the gas's fields): the
    per-particle rows and the springs of every rank joined, the clocks and counters
    (the same on all) as they are (collective)."""
    joined = {}
    for key, value in state.items():
        if key in PER_PARTICLE or key in COUPLING_ROWS or key.startswith("history_"):
            joined[key] = np.concatenate(comm.allgather(value))
        elif key not in skip:
            joined[key] = value
    return joined


def share(state: dict, sim) -> dict:
    """This rank's part of a gathered state on sim's partition: the particles in its
    cells (one on a shared face goes to the lowest rank), every spring (each rank takes
    those of its particles), and, coupled, their cells on the new partition
    (collective; a particle in no cell raises ValueError: none is lost)."""
    mine, cells = sim.owned(state["positions"])
    out = {key: (value[mine] if key in PER_PARTICLE or key in COUPLING_ROWS else value)
           for key, value in state.items()}
    if "coupling_cells" in state:
        out["coupling_cells"] = cells[mine]
    return out


def repartition(run, line, series) -> None:
    """Cut run's vessel (a gasgrain.bed.run.BedRun) afresh at its particles' positions
    and go on there (collective); `line`: where the run stands, `series`: its probes."""
    from dem_core import state as dem_state

    coupled, fields, skip = run.coupled, None, set()
    timing = run.gas_timing() if coupled is not None else None
    tau = run.sim.time - line.t0
    state = coupled.capture_state() if coupled is not None else dem_state.capture(run.sim)
    if coupled is not None:
        from fem_gas.transfer import gathered as gathered_fields

        functions = coupled.gas.state_functions()
        fields, skip = gathered_fields(functions, run.comm), set(functions)
        run.gas_writer.close()
    whole = gathered(state, run.comm, skip)
    run.slab_load = whole["positions"][:, run.slab_axis()]
    run.cut(run.slab_load)
    run.rebuild(line, (run.outlets.mass, run.outlets.count))
    local = share(whole, run.sim)
    if coupled is None:
        dem_state.restore(run.sim, local)
    else:
        run.keep_gas_frames(tau)
        run.couple(line.t0, restart=local, fields=fields, timing=timing)
        series.attach_gas(run.coupled.gas)
    series.sim, series.outlets = run.sim, run.outlets
    line.rebalances += 1
    line.balanced = imbalance(run.sim, run.comm)
    run.say(f"  repartitioned at t = {tau:.3g} s: imbalance now {line.balanced:.3f}",
            flush=True)
