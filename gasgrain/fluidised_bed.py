"""The paper's fluidised bed (Tables 1-3, Figs. 3-9): one scene, many runs.

For each case (a resolved diameter d, or a coarse grain d_f inside particles of
d_c = s d_f) the box is rain-filled to the fill height and settled once (cached as a
checkpoint with the contact history); every inflow velocity starts from that state.
A run couples the DEM with the gas (coupling.CoupledSimulation) for cases.duration
and samples the bed's pressure gradient every output.sample_every after
cases.sample_after (the start-up transient), as the pressure drop the bed carries
per unit of its settled height H:

    G = [(p_inlet - p_outlet) - rho_g g Y] / H      (Y the box height),

i.e. without the gas column's own weight. Once fluidised the bed expands and slugs,
but its time-mean pressure drop still carries its weight: G is what Eq. 34 (the
lift-off line at settled H) describes. Also sampled: the in-bed slope, the
least-squares slope of p over the pressure nodes between 15 % and 85 % of H (minus
rho_g g), the local gradient Ergun's law (Eq. 33) describes; in a packed bed it is
~8 % above G, whose H includes the loose top layer. And the walls' share: the
vertical load of the particles on all six walls, averaged over every gas step of a
sample interval, as a fraction of the bed weight: positive where the expanded bed
presses on the lid, negative where side-wall friction or the floor carries part of
the weight; Eq. 34 assumes zero. And the vertical velocity of the particles' centre of
mass, whose change over the samples is the bed's inertia: the momentum balance over
the sampled window reads Delta p A = W + wall loads + M dv/dt. A lifting bed rises
and falls back as one plug for the first few tenths of a second, so a short run's
window sees it decelerate and its mean G falls short of the weight by that much.
Walls: the box's six faces hold the particles in (vessel.top = "lid"), or five with
an open top, through which particles leave and are counted ("open"); the gas enters uniformly through the base, leaves through the top, and sees no-slip
(weakly imposed) or slip side walls.
"""

from __future__ import annotations

import hashlib
import json
import re
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from mpi4py import MPI

from dem_core import ContactModel, Simulation
from dem_core.contact_history import ContactHistory
from dem_core.insertion import RainFill
from dem_core.packing import measure_packing
from dem_core.parallel import DistributedSimulation
from gasgrain import checkpoint
from gasgrain.bed_measures import BedMeasures
from gasgrain.cases import Case, run_duration, run_name
from gasgrain.correlations import G, ergun_liftoff_velocity
from gasgrain.materials import bed_density, contact_model


def contact_law(scene: dict, case: Case) -> ContactModel:
    """The scene's contact model (Table 1's law without [[materials]]); the linear
    law's k x s^3 for a coarse grain with scale_contacts (Eq. 16, 20: the damping
    follows, as it is derived from e and the mass)."""
    return contact_model(scene, case.scale ** 3 if scene["contact"]["scale_contacts"] else 1.0)


def new_simulation(scene: dict, case: Case, partition=None) -> Simulation:
    """The box's walls: six planes, or five with vessel.top = "open" (particles that
    rise out of the box are then removed and counted). With a partition (coupling.
    partition.MeshPartition) the particles are spread over its ranks."""
    kwargs = dict(overlap_limit=scene["contact"]["overlap_limit"],
                  rotation=scene["contact"]["rotation"])
    sim = (Simulation(contact_law(scene, case), **kwargs) if partition is None
           else DistributedSimulation(partition, contact_law(scene, case), **kwargs))
    size = np.asarray(scene["vessel"]["size"], float)
    for axis in range(3):
        e = np.eye(3)[axis]
        sim.add_plane(np.zeros(3), e)  # the walls take the model's wall material
        if axis != 1 or scene["vessel"]["top"] == "lid":
            sim.add_plane(size, -e)
    return sim


def dem_dt(scene: dict, sim: Simulation) -> float:
    return sim.default_dt(scene["contact"]["dt_fraction"])


# -- settling, once per particle size ---------------------------------------------------
def settled_path(scene: dict, case: Case, folder: Path) -> Path:
    """Where the settled bed of `case` is kept: one file per diameter and everything
    else the settling depends on (box, fill, density, contact law; it runs at the
    default DEM step, t_c/20)."""
    law = contact_law(scene, case)
    implicit = scene["materials"][0]
    pair = law.pair()
    inputs = [scene["vessel"]["size"], scene["vessel"]["fill_fraction"],
              scene["vessel"]["top"], implicit["density"], pair["stiffness"],
              pair["restitution"], pair["friction"]]
    if not scene["contact"]["rotation"]:  # (appended only then: older beds keep their keys)
        inputs.append("no rotation")
    c = scene["contact"]
    if len(scene["materials"]) > 1 or c["model"] != "linear" or c["rolling"] != "none":
        inputs.append({"materials": scene["materials"], "bed": [scene["particles"]["materials"],
                       scene["particles"]["fractions"]], "wall": scene["vessel"]["wall_material"],
                       **{k: c[k] for k in ("model", "rolling", "pairs", "impact_velocity",
                                            "rolling_damping")}})
    key = hashlib.sha1(json.dumps(inputs).encode()).hexdigest()[:10]
    return folder / f"settled_{case.diameter * 1e3:g}mm_{key}.npz"


def save_settled(path: Path, bed: dict) -> None:
    """Written atomically (gasgrain.checkpoint): a killed run leaves no half a bed."""
    h = bed["history"]
    checkpoint.write(path, dict(x=bed["x"], r=bed["r"], m=bed["materials"], **{
        f"h_{f}": getattr(h, f) for f in ContactHistory.__dataclass_fields__}), bed["packing"])


def load_settled(path: Path) -> dict:
    data, packing = checkpoint.read(path)
    return {"x": data["x"], "r": data["r"], "packing": packing,
            "materials": data["m"] if "m" in data else np.zeros(len(data["r"]), np.int32),
            "history": ContactHistory(**{f: data[f"h_{f}"]
                                         for f in ContactHistory.__dataclass_fields__})}


def settled_bed(scene: dict, case: Case, folder: Path) -> dict:
    """The settled packing of `case` (positions, radii, contact history, packing
    figures), from `folder` when a run made it before."""
    path = settled_path(scene, case, folder)
    if path.exists():
        return load_settled(path)
    size = np.asarray(scene["vessel"]["size"], float)
    sim = new_simulation(scene, case)
    fill = RainFill(diameter=case.diameter, density=None,
                    target_height=scene["vessel"]["fill_fraction"] * size[1],
                    materials=tuple(scene["particles"]["materials"]),
                    fractions=tuple(scene["particles"]["fractions"]))
    t0 = time.perf_counter()
    fill.run(sim, np.zeros(3), size)
    pk = measure_packing(sim.positions, sim.radii, np.zeros(3), size)
    bed = {"x": sim.positions.copy(), "r": sim.radii.copy(), "history": sim.contact_history(),
           "materials": sim.materials.copy(),
           "packing": dict(n=pk.n, bed=pk.bed, bulk=pk.bulk, height=pk.height,
                           settle_wall_s=time.perf_counter() - t0, settle_time_s=sim.time)}
    save_settled(path, bed)
    return bed


# -- one inflow velocity --------------------------------------------------------------
@dataclass
class RunResult:
    case: str
    inflow: float
    times: list
    gradients: list       # bed pressure drop per settled height [Pa/m]
    band_gradients: list  # in-bed slope [Pa/m]
    expansion: list       # rise of the particles' mean height, relative
    wall_load: list       # vertical load of the particles on all walls / bed weight
    left: list            # particles that have left through the top (open top)
    kinetic_energy: list  # of the particles [J]
    wall_s: float
    timing: dict          # coupling.loop.LoopTiming and the number of gas steps
    n_particles: int
    # of the particles' centre of mass [m/s]; empty in runs recorded before it was
    rise_velocity: list = field(default_factory=list)

    @property
    def mean(self) -> float:
        return float(np.mean(self.gradients))

    @property
    def std(self) -> float:
        return float(np.std(self.gradients))

    @property
    def band_mean(self) -> float:
        return float(np.mean(self.band_gradients))

    @property
    def band_std(self) -> float:
        return float(np.std(self.band_gradients))


#: The sampled time series, one row per sample, as written to <run>.series.csv.
SERIES = ("times", "gradients", "band_gradients", "expansion", "wall_load", "left",
          "kinetic_energy", "rise_velocity")


class SeriesFile:
    """The samples of one run as CSV, appended and flushed as they are taken, so a
    killed run keeps every sample up to its last one."""

    def __init__(self, path: Path, result: RunResult) -> None:
        # (re)started from a checkpoint: the file holds exactly the checkpoint's samples
        self._fh = path.open("w")
        self._fh.write(",".join(SERIES) + "\n")
        for k in range(len(result.times)):
            self.append(result, k)

    def append(self, result: RunResult, k: int = -1) -> None:
        self._fh.write(",".join(repr(getattr(result, name)[k]) for name in SERIES) + "\n")
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def gas_mesh(scene: dict, comm: MPI.Comm = MPI.COMM_WORLD):
    """The scene's gas mesh on the ranks of comm; on several ranks cut in slabs along x,
    so that every rank holds an equal share of the bed (fem_gas.mesh_io.slab_partitioner)."""
    from fem_gas import box_mesh
    from fem_gas.mesh_io import read_msh

    v = scene["vessel"]
    return (read_msh(v["mesh"], comm=comm, slab_axis=0) if v["mesh"]
            else box_mesh(size=tuple(v["size"]), cells=tuple(v["cells"]), comm=comm,
                          slab_axis=0))


def _gas_solver(scene: dict, inflow: float, gm=None):
    from fem_gas import GasProperties, GasSolver, Inlet, Wall
    from fem_gas.solver_options import solver_options

    g_scene = scene["gas"]
    gm = gm or gas_mesh(scene)
    solver, options = solver_options(g_scene["solver"], g_scene["discretisation"],
                                     g_scene["petsc_options"])
    lagged = solver == "lagged_lu"
    walls = Wall(weak=True) if g_scene["walls"] == "wall" else "slip"
    return GasSolver(gm, GasProperties(g_scene["density"], g_scene["viscosity"], (0.0, -G, 0.0)),
                     {"inlet": Inlet((0.0, inflow, 0.0)), "outlet": "outlet", "walls": walls},
                     discretisation=g_scene["discretisation"], field_degree=1,
                     petsc_options=options,
                     refactor_every=g_scene["refactor_every"] if lagged else 1)


def lift_off_response_time(scene: dict, case: Case, bed: dict) -> float:
    """The drag response time of the bed's particles at their Ergun/Eq. 34 lift-off [s]."""
    from coupling.policy import response_time

    g = scene["gas"]
    void = 1.0 - bed["packing"]["bulk"]
    rho_p = bed_density(scene)
    u_lift = ergun_liftoff_velocity(void, case.fine_diameter, rho_p, g["density"], g["viscosity"])
    return response_time(g["drag"], case.diameter, case.fine_diameter, rho_p, void,
                         u_lift / void, g["density"], g["viscosity"])


def gas_dt_for(scene: dict, case: Case, bed: dict) -> float:
    """gas.gas_dt, capped at half the drag response time of the bed's particles at
    their Ergun/Eq. 34 lift-off (coupling.policy: the coupling's stability limit)."""
    from coupling.policy import stable_gas_dt

    return stable_gas_dt(scene["gas"]["gas_dt"], lift_off_response_time(scene, case, bed))


def holds_gas_forces(scene: dict, case: Case, bed: dict) -> bool:
    """gas.hold_forces, with "auto" resolved: held where the gas step is short against
    the lift-off response time (coupling.policy.can_hold_forces)."""
    from coupling.policy import can_hold_forces, stable_gas_dt

    setting = scene["gas"]["hold_forces"]
    if setting != "auto":
        return setting
    tau = lift_off_response_time(scene, case, bed)
    return can_hold_forces(stable_gas_dt(scene["gas"]["gas_dt"], tau), tau)


def checkpoint_path(run_dir: Path, name: str, comm) -> Path:
    """A serial run's checkpoint is <run>.ckpt.npz; a decomposed run keeps one per rank
    (<run>.ckpt.rank<r>of<n>.npz), each with that rank's particles and gas dofs."""
    return run_dir / (f"{name}.ckpt.npz" if comm.size == 1
                      else f"{name}.ckpt.rank{comm.rank}of{comm.size}.npz")


def _read_checkpoint(run_dir: Path | None, name: str, comm):
    """(state, record) of this run's checkpoint for this rank count, (None, {}) if there
    is none; a checkpoint written on another number of ranks is refused by name. Every
    rank resumes from the same step: the newest one all ranks hold."""
    if run_dir is None:
        return None, {}
    path = checkpoint_path(run_dir, name, comm)
    held = [p for p in (path, checkpoint.previous(path)) if p.exists()]  # newest first
    if comm.allreduce(int(bool(held)), op=MPI.MIN):
        state, record = checkpoint.read(held[0])
        common = comm.allreduce(_steps(state), op=MPI.MIN)
        if _steps(state) > common and len(held) > 1:
            state, record = checkpoint.read(held[1])
        if not comm.allreduce(int(_steps(state) == common), op=MPI.MIN):
            raise checkpoint.CheckpointError(
                f"the checkpoints of run {name} on its {comm.size} ranks hold no common "
                f"step (this rank's: {held[0]}); delete {name}.ckpt* in {run_dir} to "
                f"start that run afresh")
        return state, record
    others = sorted(p.name for p in run_dir.glob(f"{name}.ckpt*.npz")
                    if _ranks_written_on(p.name) != comm.size)
    if others:
        raise checkpoint.CheckpointError(
            f"run {name} was checkpointed on another number of MPI ranks ({others[0]}); "
            f"resume it with that many ranks, or delete its checkpoint files to start "
            f"that run afresh")
    return None, {}


def _ranks_written_on(checkpoint_name: str) -> int:
    """n of a checkpoint file named as checkpoint_path names it (...rank<r>of<n>...)."""
    found = re.search(r"\.rank\d+of(\d+)\.", checkpoint_name)
    return int(found.group(1)) if found else 1


def _steps(state: dict) -> int:
    """The coupled steps a checkpoint's state has run (CoupledSimulation.capture_state)."""
    return int(state["coupling_counts"][0])


def coupled_run(scene: dict, case: Case, bed: dict, inflow: float, gm, restart=None):
    """The DEM, the gas and their coupling (coupling.CoupledSimulation) of one run on the
    gas mesh gm, from the settled bed or from a checkpoint's state `restart`;
    returns (sim, gas, run)."""
    import dolfinx_solver  # noqa: F401  (before dolfinx)

    from coupling import CoupledSimulation
    from coupling.partition import MeshPartition

    g_scene, size = scene["gas"], scene["vessel"]["size"]
    decomposed = gm.mesh.comm.size > 1
    sim = new_simulation(scene, case, MeshPartition(gm) if decomposed else None)
    sim.enable_gas(g_scene["drag"], g_scene["density"], g_scene["viscosity"],
                   g_scene["pressure_gradient_force"], holds_gas_forces(scene, case, bed))
    if restart is None:
        # decomposed: every rank passes the whole bed and keeps the particles in its cells
        sim.add_particles(bed["x"], bed["r"], material=bed["materials"],
                          **({"replicated": True} if decomposed else {}))
        sim.set_contact_history(bed["history"])
        sim.dt = dem_dt(scene, sim)
        sim.drag_scale[:] = case.scale  # Eq. 25, 28: C_d and Re at d_f, drag x s
    gas = _gas_solver(scene, inflow, gm)
    open_top = scene["vessel"]["top"] == "open"
    try:
        run = CoupledSimulation(sim, gas, gas_dt=gas_dt_for(scene, case, bed),
                                filter_length=g_scene["filter_length"] or None, restart=restart,
                                exits=(lambda x: x[:, 1] > size[1]) if open_top else None)
    except ValueError as e:
        if restart is None:
            raise
        raise checkpoint.CheckpointError(
            f"{e} (delete run {run_name(case, inflow)}'s .ckpt files in the study's runs/ "
            f"folder to start that run afresh)") from None
    return sim, gas, run


def run_inflow(scene: dict, case: Case, bed: dict, inflow: float, out: Path | None,
               report=None, run_dir: Path | None = None,
               comm: MPI.Comm = MPI.COMM_WORLD) -> RunResult:
    """Couple the settled bed with gas entering at `inflow` (superficial, m/s), serial
    or decomposed over the ranks of comm (every rank calls it with the same arguments;
    its rank 0 writes the files). report(simulated_seconds,
    particle_steps) is called after each gas step. run_dir: where the run keeps its
    checkpoint(s) (every output.checkpoint_every and at the end) and <run>.series.csv
    (the samples, flushed as taken); a checkpoint found there is resumed, and a serial
    run is then the same, bit for bit, as the run it was taken from."""
    g_scene, size = scene["gas"], scene["vessel"]["size"]
    name = run_name(case, inflow)
    gm = gas_mesh(scene, comm)
    restart, record = _read_checkpoint(run_dir, name, comm)
    sim, gas, run = coupled_run(scene, case, bed, inflow, gm, restart)
    held = holds_gas_forces(scene, case, bed)
    measures = BedMeasures(sim, gas, bed["packing"]["height"], size[1], g_scene["density"])
    every = scene["output"]["sample_every"]
    if restart is None:
        start = measures.particles()
        record = {"result": asdict(RunResult(name, inflow, [], [], [], [], [], [], [], 0.0,
                                             {}, start.count)),
                  "next_sample": scene["cases"]["sample_after"], "walls_sum": 0.0,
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
    ckpt_steps = max(1, int(round(scene["output"]["checkpoint_every"] / run.gas_dt)))
    steps = int(round(run_duration(scene, inflow) / run.gas_dt))
    t0 = time.perf_counter() - res.wall_s
    c0 = time.process_time() - record.get("cpu_s", 0.0)  # this rank's CPU seconds
    if report is not None and run.steps:  # resumed: the bar starts where the run stands
        report(run.steps * run.gas_dt, 0)

    def save_checkpoint():
        res.wall_s = time.perf_counter() - t0
        checkpoint.write_keeping_previous(checkpoint_path(run_dir, name, comm),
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
        comm.barrier()  # every rank holds the final checkpoint: the previous ones can go
        checkpoint.previous(checkpoint_path(run_dir, name, comm)).unlink(missing_ok=True)
    if series is not None:
        series.close()
    res.wall_s = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
    res.timing = dict(asdict(run.timing), gas_steps=run.steps,
                      cpu_s=comm.allreduce(time.process_time() - c0, op=MPI.SUM),
                      gas_assemble_s=gas.timing.assemble_s, gas_solve_s=gas.timing.solve_s,
                      krylov_iterations=gas.timing.iterations, ranks=comm.size,
                      hold_forces=held)
    if out is not None and scene["output"]["snapshot"]:
        from gasgrain.snapshots import write_snapshot
        write_snapshot(out / name, sim, gas, size)
    return res


def result_json(r: RunResult) -> dict:
    return dict(asdict(r), mean=r.mean, std=r.std, band_mean=r.band_mean, band_std=r.band_std)


def result_from_json(data: dict) -> RunResult:
    return RunResult(**{k: data[k] for k in RunResult.__dataclass_fields__ if k in data})
