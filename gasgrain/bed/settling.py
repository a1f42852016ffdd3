"""A bed run's settling: the particles put in (a rain fill releasing its layers), then
the bed left without gas, open boundaries closed, until it is at rest."""

from __future__ import annotations

import math

import numpy as np
from mpi4py import MPI

from gasgrain.bed.probes import bed_top
from gasgrain.bed.rain import Rain

#: Rest is not checked before a bed let go at rest would fall at this many rest speeds.
REST_CHECK_FROM = 10.0


def settle(run) -> dict:
    """Run without gas, open boundaries closed (a rain fill first releases its
    layers), until the rms speed is below settle.rest_speed or settle.max_time has
    passed since the last particle was in."""
    run.sim = sim = run.simulation()
    st = run.scene.settle
    if run.scene.fill.method != "rain":  # (a rain fill adds them layer by layer)
        run.add_particles(np.arange(len(run.particles.d)), run.particles.x)
        if run.particles.history is not None:  # (a settled bed's springs)
            sim.set_contact_history(run.particles.history)
    else:
        rain = Rain(run, run.scene.fill.rain_speed)
        every = max(1, int(round(rain.check_every / sim.dt)))
        while not rain.done:
            rain.release()
            sim.step(every)
        run.keep_first(rain.n)
        run.say(f"  rained in {len(run.particles.d)} particles in {sim.time:.3g} s",
                 flush=True)
    end = sim.time + st.max_time
    # a bed let go at rest falls at g t: not at rest before it would fall at
    # REST_CHECK_FROM times the rest speed (so a short check_every cannot stop it mid-air)
    g = math.hypot(*run.scene.vessel.gravity)
    earliest = sim.time + REST_CHECK_FROM * st.rest_speed / g
    chunk = max(1, int(round(st.check_every / sim.dt)))
    rms, settled = math.inf, st.max_time == 0
    while sim.time < end - 0.5 * sim.dt and not settled:
        sim.step(min(chunk, max(1, int(round((end - sim.time) / sim.dt)))))
        rms = rms_speed(sim, run.comm)
        settled = rms < st.rest_speed and sim.time >= earliest - 0.5 * sim.dt
    run.say(f"  settled: {settled} after {sim.time:.3g} s (rms speed "
             f"{rms if math.isfinite(rms) else 0:.3g} m/s)", flush=True)
    if run.scene.fill.height:  # (short of it only if the draw ran out)
        top = bed_top(sim.positions, sim.radii, run.up, run.comm)
        run.say(f"  bed top at {top:.4g} m (fill.height {run.scene.fill.height:g} m)",
                 flush=True)
    return {"settle_time": sim.time, "settled": bool(settled),
            "rms_speed": rms if math.isfinite(rms) else 0.0,
            "inserted": len(run.particles.d)}

def rms_speed(sim, comm) -> float:
    v2 = comm.allreduce(float((sim.velocities ** 2).sum()), op=MPI.SUM)
    n = comm.allreduce(sim.n_particles, op=MPI.SUM)
    return math.sqrt(v2 / max(n, 1))
