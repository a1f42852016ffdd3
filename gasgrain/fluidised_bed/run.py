"""One inflow of the fluidised-bed study: the settled bed coupled with the gas
entering at that velocity, sampled (gasgrain.bed_measures), checkpointed and
resumable."""

from __future__ import annotations

import time
from dataclasses import asdict
from pathlib import Path

from mpi4py import MPI

from gasgrain import checkpoint
from gasgrain.bed_measures import BedMeasures
from gasgrain.cases import Case, run_duration, run_name
from gasgrain.correlations import G, ergun_liftoff_velocity
from gasgrain.fluidised_bed.results import RunResult, SeriesFile
from gasgrain.fluidised_bed.settling import dem_dt, new_simulation
from gasgrain.materials import bed_density
from gasgrain.scene_model import StudyScene


def gas_mesh(scene: StudyScene, comm: MPI.Comm = MPI.COMM_WORLD):
    """The scene's gas mesh on the ranks of comm; on several ranks cut in slabs along x,
    so that every rank holds an equal share of the bed (fem_gas.mesh_io.slab_partitioner)."""
    from fem_gas import box_mesh
    from fem_gas.mesh_io import read_msh

    v = scene.vessel
    return (read_msh(v.mesh, comm=comm, slab_axis=0) if v.mesh
            else box_mesh(size=tuple(v.size), cells=tuple(v.cells), comm=comm, slab_axis=0))


def _gas_solver(scene: StudyScene, inflow: float, gm=None):
    from fem_gas import GasProperties, GasSolver, Inlet, Wall
    from fem_gas.solver_options import solver_options

    g_scene = scene.gas
    gm = gm or gas_mesh(scene)
    solver, options = solver_options(g_scene.solver, g_scene.discretisation,
                                     g_scene.petsc_options)
    lagged = solver == "lagged_lu"
    walls = Wall(weak=True) if g_scene.walls == "wall" else "slip"
    return GasSolver(gm, GasProperties(g_scene.density, g_scene.viscosity, (0.0, -G, 0.0)),
                     {"inlet": Inlet((0.0, inflow, 0.0)), "outlet": "outlet", "walls": walls},
                     discretisation=g_scene.discretisation, field_degree=1,
                     petsc_options=options,
                     refactor_every=g_scene.refactor_every if lagged else 1)


def lift_off_response_time(scene: StudyScene, case: Case, bed: dict) -> float:
    """The drag response time of the bed's particles at their Ergun/Eq. 34 lift-off [s]."""
    from coupling.policy import response_time

    g = scene.gas
    void = 1.0 - bed["packing"]["bulk"]
    rho_p = bed_density(scene)
    u_lift = ergun_liftoff_velocity(void, case.fine_diameter, rho_p, g.density, g.viscosity)
    return response_time(g.drag, case.diameter, case.fine_diameter, rho_p, void,
                         u_lift / void, g.density, g.viscosity)


def gas_dt_for(scene: StudyScene, case: Case, bed: dict) -> float:
    """gas.gas_dt, capped at half the drag response time of the bed's particles at
    their Ergun/Eq. 34 lift-off (coupling.policy: the coupling's stability limit)."""
    from coupling.policy import stable_gas_dt

    return stable_gas_dt(scene.gas.gas_dt, lift_off_response_time(scene, case, bed))


def holds_gas_forces(scene: StudyScene, case: Case, bed: dict) -> bool:
    """gas.hold_forces, with "auto" resolved: held where the gas step is short against
    the lift-off response time (coupling.policy.can_hold_forces)."""
    from coupling.policy import can_hold_forces, stable_gas_dt

    setting = scene.gas.hold_forces
    if setting != "auto":
        return setting
    tau = lift_off_response_time(scene, case, bed)
    return can_hold_forces(stable_gas_dt(scene.gas.gas_dt, tau), tau)


def coupled_run(scene: StudyScene, case: Case, bed: dict, inflow: float, gm, restart=None):
    """The DEM, the gas and their coupling (coupling.CoupledSimulation) of one run on the
    gas mesh gm, from the settled bed or from a checkpoint's state `restart`;
    returns (sim, gas, run)."""
    import dolfinx_solver  # noqa: F401  (before dolfinx)

    from coupling import CoupledSimulation
    from coupling.partition import MeshPartition
    from dem_core.spatial_order import sort_interval

    g_scene, size = scene.gas, scene.vessel.size
    decomposed = gm.mesh.comm.size > 1
    sim = new_simulation(scene, case, MeshPartition(gm) if decomposed else None)
    sim.enable_gas(g_scene.drag, g_scene.density, g_scene.viscosity,
                   g_scene.pressure_gradient_force, holds_gas_forces(scene, case, bed))
    if restart is None:
        # decomposed: every rank passes the whole bed and keeps the particles in its cells
        sim.add_particles(bed["x"], bed["r"], material=bed["materials"],
                          **({"replicated": True} if decomposed else {}))
        sim.set_contact_history(bed["history"])
        sim.dt = dem_dt(scene, sim)
        sim.drag_scale[:] = case.scale  # Eq. 25, 28: C_d and Re at d_f, drag x s
    sim.sort_every = sort_interval(len(bed["x"]))  # (a restart's step count keeps its sorts)
    if sim.sort_every and restart is None:
        sim.sort_spatially()  # the settled bed's rows in the fill's order
    gas = _gas_solver(scene, inflow, gm)
    open_top = scene.vessel.top == "open"
    try:
        run = CoupledSimulation(sim, gas, gas_dt=gas_dt_for(scene, case, bed),
                                filter_length=g_scene.smoothing_length(case.diameter),
                                restart=restart,
                                exits=(lambda x: x[:, 1] > size[1]) if open_top else None)
    except ValueError as e:
        if restart is None:
            raise
        raise checkpoint.CheckpointError(
            f"{e} (delete run {run_name(case, inflow)}'s .ckpt files in the study's runs/ "
            f"folder to start that run afresh)") from None
    return sim, gas, run


def run_inflow(scene: StudyScene, case: Case, bed: dict, inflow: float, out: Path | None,
               report=None, run_dir: Path | None = None,
               comm: MPI.Comm = MPI.COMM_WORLD) -> RunResult:
    """Couple the settled bed with gas entering at `inflow` (superficial, m/s), serial
    or decomposed over the ranks of comm (every rank calls it with the same arguments;
    its rank 0 writes the files). report(simulated_seconds,
    particle_steps) is called after each gas step. run_dir: where the run keeps its
    checkpoint(s) (every output.checkpoint_every and at the end) and <run>.series.csv
    (the samples, flushed as taken); a checkpoint found there is resumed, and a serial
    run is then the same, bit for bit, as the run it was taken from."""
    g_scene, size = scene.gas, scene.vessel.size
    name = run_name(case, inflow)
    gm = gas_mesh(scene, comm)
    restart, record = checkpoint.read_common(run_dir, name, comm)
    sim, gas, run = coupled_run(scene, case, bed, inflow, gm, restart)
    held = holds_gas_forces(scene, case, bed)
    measures = BedMeasures(sim, gas, bed["packing"]["height"], size[1], g_scene.density)
    every = scene.output.sample_every
    if restart is None:
        start = measures.particles()
        record = {"result": asdict(RunResult(name, inflow, [], [], [], [], [], [], [], 0.0,
                                             {}, start.count)),
                  "next_sample": scene.cases.sample_after, "walls_sum": 0.0,
                  "walls_n": 0, "y_mean0": start.mean_height}
    else:
        for k, v in record["loop_timing"].items():
            setattr(run.timing, k, v)
        for k, v in record["gas_timing"].items():
            setattr(gas.timing, k, v)
    res = RunResult(**record["result"])
    # a checkpoint of an older version has no velocities for its samples
    res.rise_velocity += [float("nan")] * (len(res.times) - len(res.rise_velocity))
    next_sample, y_mean0 = record["next_sample"], record["y_mean0"]
    walls_sum, walls_n = record["walls_sum"], record["walls_n"]  # since the last sample
    writes = run_dir is not None and comm.rank == 0
    series = SeriesFile(run_dir / f"{name}.series.csv", res) if writes else None
    ckpt_steps = max(1, int(round(scene.output.checkpoint_every / run.gas_dt)))
    steps = int(round(run_duration(scene, inflow) / run.gas_dt))
    t0 = time.perf_counter() - res.wall_s
    c0 = time.process_time() - record.get("cpu_s", 0.0)  # this rank's CPU seconds
    if report is not None and run.steps:  # resumed: the bar starts where the run stands
        report(run.steps * run.gas_dt, 0)

    def save_checkpoint():
        res.wall_s = time.perf_counter() - t0
        checkpoint.write_keeping_previous(checkpoint.rank_path(run_dir, name, comm),
                                          run.capture_state(), {
            "result": asdict(res), "cpu_s": time.process_time() - c0,
            "next_sample": next_sample, "walls_sum": walls_sum,
            "walls_n": walls_n, "y_mean0": y_mean0, "loop_timing": asdict(run.timing),
            "gas_timing": asdict(gas.timing)})

    while run.steps < steps:
        done = run.timing.particle_steps
        run.step()
        if report is not None:
            report(run.gas_dt, run.timing.particle_steps - done)
        if run.time > next_sample - every:
            walls_sum += measures.vertical_wall_load()
            walls_n += 1
        if run.time >= next_sample - 1e-12:
            next_sample += every
            now = measures.particles()
            res.times.append(run.time)
            res.gradients.append(measures.drop_gradient())
            res.band_gradients.append(measures.band_gradient())
            present = now.count > 0  # an open top may have let every one go
            res.expansion.append(now.mean_height / y_mean0 - 1.0)
            res.wall_load.append(walls_sum / walls_n / now.weight if present else float("nan"))
            res.left.append(run.left)
            res.kinetic_energy.append(now.kinetic_energy)
            res.rise_velocity.append(now.rise_velocity)
            walls_sum, walls_n = 0.0, 0
            if series is not None:
                series.append(res)
        if run_dir is not None and (run.steps % ckpt_steps == 0 or run.steps == steps):
            save_checkpoint()
    if run_dir is not None:
        checkpoint.remove(run_dir, name, comm, keep_last=True)
    if series is not None:
        series.close()
    res.wall_s = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
    res.timing = dict(asdict(run.timing), gas_steps=run.steps,
                      cpu_s=comm.allreduce(time.process_time() - c0, op=MPI.SUM),
                      gas_assemble_s=gas.timing.assemble_s, gas_solve_s=gas.timing.solve_s,
                      krylov_iterations=gas.timing.iterations, ranks=comm.size,
                      hold_forces=held)
    if out is not None and scene.output.snapshot:
        from gasgrain.snapshots import write_snapshot
        write_snapshot(out / name, sim, gas, size)
    return res
