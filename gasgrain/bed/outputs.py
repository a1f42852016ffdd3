"""What a bed run writes besides its probes: the particles' ParaView files, the
sections figure (the settled bed beside the end) and summary.json's record."""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

from gasgrain.bed.rebalance import imbalance
from gasgrain.snapshots import write_pvd, write_vtp


class NoFiles:
    """The gas's writer where output.paraview = false: it writes nothing."""

    def write(self) -> None:
        pass

    def close(self) -> None:
        pass


def snapshot(run, tau: float, entries: list) -> None:
    """particles_<k>.vtp (velocity, diameter, species; coupled, the gas's force on each)
    and particles.pvd (rank 0), unless output.paraview = false."""
    if not run.scene.output.paraview or (entries and abs(entries[-1][0] - tau) < 1e-12):
        return
    sim = run.sim
    coupled = run.coupled is not None
    force = sim.gas_force.copy() if coupled else np.zeros((sim.n_particles, 0))
    parts = run.comm.gather((sim.positions.copy(), sim.velocities.copy(), sim.radii.copy(),
                              sim.ids.copy(), force), root=0)
    if run.comm.rank != 0:
        return
    x, v, r, ids, force = (np.concatenate(a) for a in zip(*parts))
    species = run.particles.species[ids]  # ids number the particles as filled
    name = f"particles_{len(entries):04d}.vtp"
    data = {"velocity": v, "diameter": 2 * r, "species": species}
    write_vtp(run.out / name, x, {**data, "gas_force": force} if coupled else data)
    entries.append((tau, name))
    write_pvd(run.out / "particles.pvd", entries)
    frame = {"x": x, "r": r, "species": species, "rise": v @ run.up, "t": tau}
    run.frames = [run.frames[0] if run.frames else frame, frame]  # the first, the last


def figures(run, series, summary: dict) -> None:
    """sections.png: the settled bed beside the end, at the vessel's mid-plane; and
    probes.png, the probes in time."""
    from gasgrain.figures import series_figure
    from gasgrain.snapshots import sections_figure

    if run.scene.probes:
        series_figure(run.out / "probes.png", series.names, series.rows,
                      f"{run.scene.scene.name}: {summary['inserted']} particles")

    up = int(np.argmax(np.abs(run.scene.vessel.gravity)))
    across = run.slab_axis()
    first, last = run.frames
    sections_figure(run.out / "sections.png",
                    [("settled, t = 0", first), (f"end, t = {last['t']:.3g} s", last)],
                    run.geometry.lo, run.geometry.hi, (across, up, 3 - across - up),
                    [sp.name for sp in run.scene.species], run.scene.scene.name)


def summary(run, settling: dict, series, line) -> dict:
    """summary.json's record: the particles in, present and left, the settling, each
    probe's last value and second-half mean, the balance and the run's cost
    (collective)."""
    comm, sim = run.comm, run.sim
    present_mass = comm.allreduce(float(sim.masses.sum()), op=MPI.SUM)
    left = {g: {"count": comm.allreduce(run.outlets.count[g], op=MPI.SUM),
                "mass": comm.allreduce(run.outlets.mass[g], op=MPI.SUM)}
            for g in run.outlets.planes}
    rows = np.array(series.rows)
    half = rows[rows[:, 0] >= 0.5 * run.scene.run.duration]
    probes = {name: {"final": float(rows[-1, k]),
                     "mean_second_half": float(np.nanmean(half[:, k])) if len(half) and
                     np.isfinite(half[:, k]).any() else None}
              for k, name in enumerate(series.names) if k}
    return {"name": run.scene.scene.name, "ranks": comm.size,
            "inserted": len(run.particles.d), "inserted_mass": run.inserted_mass,
            "inserted_volume": run.inserted_volume,
            "sauter_diameter": run.sauter_diameter,
            "present": run.count(), "present_mass": present_mass, "left": left,
            "species": {sp.name: int((run.particles.species == k).sum())
                        for k, sp in enumerate(run.scene.species)},
            **settling, "duration": run.scene.run.duration,
            "gas": run.scene.gas is not None,
            "imbalance": imbalance(run.sim, run.comm), "rebalances": line.rebalances,
            "probes": probes, "wall_s": run.wall_s(line),
            "cpu_s": comm.allreduce(run.cpu_s(line), op=MPI.SUM),
            "timing": None if run.coupled is None else {
                **run.gas_timing()["loop"], "gas_steps": run.coupled.steps,
                "gas_assemble_s": run.coupled.gas.timing.assemble_s,
                "gas_solve_s": run.coupled.gas.timing.solve_s,
                "krylov_iterations": run.coupled.gas.timing.iterations,
                "hold_forces": run.holds_forces}}
