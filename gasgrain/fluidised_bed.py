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
sample interval, as a fraction of the bed weight. The bed's momentum balance reads
Delta p A = W + sum of wall loads (time-averaged): positive where the expanded bed
presses on the lid, negative where side-wall friction or the floor carries part of
the weight; Eq. 34 assumes zero.
Walls: the box's six faces hold the particles in (none leave through the top); the
gas enters uniformly through the base, leaves through the top, and sees no-slip
(weakly imposed) or slip side walls.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from dem_core import ContactLaw, Simulation
from dem_core.contact_history import ContactHistory
from dem_core.insertion import RainFill
from dem_core.packing import measure_packing

G = 9.81


@dataclass(frozen=True)
class Case:
    """One bed: particles of `diameter`, whose drag is that of fine particles of
    `fine_diameter` (equal for a resolved run; s = diameter / fine_diameter)."""

    diameter: float
    fine_diameter: float

    @property
    def scale(self) -> float:
        return self.diameter / self.fine_diameter

    @property
    def coarse(self) -> bool:
        return self.scale > 1.0 + 1e-12

    @property
    def name(self) -> str:
        mm = lambda d: f"{d * 1e3:g}mm"  # noqa: E731
        return f"cg_{mm(self.fine_diameter)}_in_{mm(self.diameter)}" if self.coarse \
            else f"resolved_{mm(self.diameter)}"


def cases_of(scene: dict) -> list[Case]:
    c = scene["cases"]
    return ([Case(d, d) for d in c["resolved"]]
            + [Case(coarse, fine) for fine, coarse in c["coarse_grain"]])


def contact_law(scene: dict, case: Case) -> ContactLaw:
    """Table 1's contact law; k x s^3 for a coarse grain with scale_contacts (Eq. 16,
    20: the damping follows, as it is derived from e and the mass)."""
    c = scene["contact"]
    k = c["stiffness"] * (case.scale ** 3 if c["scale_contacts"] else 1.0)
    return ContactLaw(stiffness=k, restitution=c["restitution"], friction=c["friction"])


def new_simulation(scene: dict, case: Case) -> Simulation:
    sim = Simulation(contact_law(scene, case))
    sim.add_box((0.0, 0.0, 0.0), scene["vessel"]["size"])
    return sim


def _dem_dt(scene: dict, sim: Simulation) -> float:
    return sim.contact_time() / scene["contact"]["dt_fraction"]


# -- settling, once per particle size ---------------------------------------------------
def settled_path(scene: dict, case: Case, folder: Path) -> Path:
    """Where the settled bed of `case` is kept: one file per diameter and stiffness."""
    k = contact_law(scene, case).stiffness
    return folder / f"settled_{case.diameter * 1e3:g}mm_k{k:g}.npz"


def save_settled(path: Path, bed: dict) -> None:
    """Write atomically (write, then rename): a killed run leaves no half a bed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".tmp.npz")
    h = bed["history"]
    np.savez(tmp, x=bed["x"], r=bed["r"], packing=json.dumps(bed["packing"]),
             **{f"h_{f}": getattr(h, f) for f in ContactHistory.__dataclass_fields__})
    tmp.rename(path)


def load_settled(path: Path) -> dict:
    data = dict(np.load(path))
    return {"x": data["x"], "r": data["r"], "packing": json.loads(str(data["packing"])),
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
    fill = RainFill(diameter=case.diameter, density=scene["particles"]["density"],
                    target_height=scene["vessel"]["fill_fraction"] * size[1])
    t0 = time.perf_counter()
    fill.run(sim, np.zeros(3), size)
    pk = measure_packing(sim.positions, sim.radii, np.zeros(3), size)
    bed = {"x": sim.positions.copy(), "r": sim.radii.copy(), "history": sim.contact_history(),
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
    wall_s: float
    timing: dict          # coupling.loop.LoopTiming and the number of gas steps
    n_particles: int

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


def run_inflow(scene: dict, case: Case, bed: dict, inflow: float, out: Path | None,
               report=None) -> RunResult:
    """Couple the settled bed with gas entering at `inflow` (superficial, m/s).
    report(simulated_seconds, particle_steps) is called after each gas step."""
    import dolfinx_solver  # noqa: F401  (before dolfinx)

    from coupling import CoupledSimulation
    from fem_gas import GasProperties, GasSolver, Inlet, Wall, box_mesh
    from fem_gas.solver import DIRECT, LAGGED_LU

    g_scene, size = scene["gas"], scene["vessel"]["size"]
    sim = new_simulation(scene, case)
    sim.add_particles(bed["x"], bed["r"], scene["particles"]["density"])
    sim.set_contact_history(bed["history"])
    sim.dt = _dem_dt(scene, sim)
    sim.enable_gas(g_scene["drag"], g_scene["density"], g_scene["viscosity"])
    sim.drag_scale[:] = case.scale  # Eq. 25, 28: C_d and Re at d_f, drag x s
    gm = box_mesh(size=tuple(size), cells=tuple(scene["vessel"]["cells"]))
    lagged = g_scene["solver"] == "lagged_lu"
    options = dict(LAGGED_LU if lagged else DIRECT, **g_scene["petsc_options"])
    walls = Wall(weak=True) if g_scene["walls"] == "wall" else "slip"
    gas = GasSolver(gm, GasProperties(g_scene["density"], g_scene["viscosity"], (0.0, -G, 0.0)),
                    {"inlet": Inlet((0.0, inflow, 0.0)), "outlet": "outlet", "walls": walls},
                    petsc_options=options, refactor_every=g_scene["refactor_every"] if lagged else 1)
    filter_length = g_scene["filter_length"] or None
    run = CoupledSimulation(sim, gas, gas_dt=g_scene["gas_dt"], filter_length=filter_length)

    height = bed["packing"]["height"]
    y = gas.Q.tabulate_dof_coordinates()[:, 1]
    band = (y > 0.15 * height) & (y < 0.85 * height)
    base, top = np.isclose(y, 0.0), np.isclose(y, size[1])  # uniform grid: nodal = area mean
    rho_g_g = g_scene["density"] * G
    y_mean0 = float(sim.positions[:, 1].mean())
    res = RunResult(case.name, inflow, [], [], [], [], [], 0.0, {}, sim.n_particles)
    weight = float(sim.masses.sum()) * G
    t0 = time.perf_counter()
    next_sample = scene["cases"]["sample_after"]
    steps = int(round(scene["cases"]["duration"] / run.gas_dt))
    every = scene["output"]["sample_every"]
    walls_sum, walls_n = 0.0, 0  # vertical wall loads since the last sample
    for _ in range(steps):
        run.step()
        if report is not None:
            report(run.gas_dt, run.coupling_interval * sim.n_particles)
        if run.time > next_sample - every:
            walls_sum += float(sim.wall_loads()[:, 1].sum())
            walls_n += 1
        if run.time >= next_sample - 1e-12:
            next_sample += every
            p = gas.p.x.array
            res.times.append(run.time)
            res.gradients.append(float((p[base].mean() - p[top].mean() - rho_g_g * size[1])
                                       / height))
            res.band_gradients.append(float(-np.polyfit(y[band], p[band], 1)[0] - rho_g_g))
            res.expansion.append(float(sim.positions[:, 1].mean() / y_mean0 - 1.0))
            res.wall_load.append(walls_sum / walls_n / weight)
            walls_sum, walls_n = 0.0, 0
    res.wall_s = time.perf_counter() - t0
    res.timing = dict(asdict(run.timing), gas_steps=run.steps,
                      gas_assemble_s=gas.timing.assemble_s, gas_solve_s=gas.timing.solve_s,
                      krylov_iterations=gas.timing.iterations)
    if out is not None and scene["output"]["snapshot"]:
        from gasgrain.snapshots import write_snapshot
        write_snapshot(out / f"{case.name}_U{inflow:g}", sim, gas, size)
    return res


def result_json(r: RunResult) -> dict:
    return dict(asdict(r), mean=r.mean, std=r.std, band_mean=r.band_mean, band_std=r.band_std)
