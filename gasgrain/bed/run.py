"""Running a bed scene: mesh the vessel, fill it, settle, then the run with its
schedule (open boundaries opening at their times, the gas on at gas.start, inlet
velocities piecewise linear in time), its probes and its files.

Serially the particles are a plain dem_core.Simulation, and DEM only nothing of the
gas stack is imported. With [gas] the vessel's mesh is also the gas mesh; under
mpiexec it is the particles' decomposition too, cut in slabs (gasgrain.bed.rebalance).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict
from pathlib import Path
from typing import Callable

import numpy as np
from mpi4py import MPI

from dem_core import state as dem_state
from gasgrain.bed.fill import Particles, density_of, initial_particles, up_of
from gasgrain.bed.gas import inlet_direction
from gasgrain.bed.geometry import VesselGeometry, mesh_vessel
from gasgrain.bed.model import BedScene
from gasgrain import checkpoint
from gasgrain.bed import outputs, rebalance, resume, settled
from gasgrain.bed.probes import Outlets, ProbeSeries, bed_top, check_plane_heights
from gasgrain.bed.settling import settle
from gasgrain.bed.rebalance import imbalance
from gasgrain.materials import contact_model
from gasgrain.scene_checks import check_cell_size


class BedRun:
    """One run of a bed scene in `out` (rank 0 writes the files)."""

    def __init__(self, scene: BedScene, out: Path, comm: MPI.Comm = MPI.COMM_WORLD,
                 say=print, cache: Path | None = None,
                 report: Callable[[float, int], None] | None = None,
                 bed_void: float | None = None) -> None:
        """report(simulated seconds, particle steps): called after each step of the run
        phase (a progress bar's); bed_void: the settled bed's void fraction, for the gas
        step's cap (None: measured, 1 - the solids' volume over the vessel's below the
        bed's top)."""
        self.scene, self.out, self.comm, self.say = scene, out, comm, say
        self.cache, self.report, self.bed_void = cache, report, bed_void
        self.wall0, self.cpu0 = time.perf_counter(), time.process_time()
        self.geometry = VesselGeometry(mesh_vessel(scene, out, comm))
        for b in scene.boundaries:  # flat, or refused before any work
            if b.particles == "open":
                self.geometry.plane(b.group)
            if b.gas == "inlet" and scene.gas is not None:
                inlet_direction(self.geometry, b)
        check_plane_heights(scene, self.geometry)
        self.particles = initial_particles(scene, self.geometry)
        self.gas_mesh = self.slab_load = None  # (slab_load: where a rebalance last cut)
        if scene.gas is not None:
            d_max = float(self.particles.d.max())
            check_cell_size(self.geometry.smallest_edge(), d_max,
                            scene.gas.smoothing_length(d_max),
                            f"vessel ({self.geometry.path.name}; coarsen with vessel.parameters "
                            f"h, orifice_h, inlet_h)")
        if scene.gas is not None or comm.size > 1:
            self.cut(self.particles.x[:, self.slab_axis()])
        self.up = up_of(scene)
        self._count_inserted()
        self.contact = contact_model(scene.contact, scene.materials, scene.vessel.wall_material)
        self.dem_dt = self._dem_dt()
        self.sim = self.outlets = self.coupled = None  # (built to settle, or from the cache)
        self.frames: list[dict] = []  # (rank 0) the first and last particle snapshots
        self.series = None  # the probes, once run() has sampled them

    # -- building ---------------------------------------------------------------------
    def _count_inserted(self) -> None:
        p = self.particles
        self.inserted_mass = float(np.sum(self._densities(p.species) * math.pi / 6 * p.d ** 3))
        # the solids' volume, and the Sauter mean of the diameters whose drag the
        # particles take (d / s for a coarse grain): what Ergun's equation reads
        fine = p.d / np.array([sp.coarse_grain for sp in self.scene.species])[p.species]
        self.inserted_volume = float(np.sum(math.pi / 6 * p.d ** 3))
        self.sauter_diameter = float(np.sum(fine ** 3) / np.sum(fine ** 2))

    def keep_first(self, n: int) -> None:
        """Only the first n particles of the draw are in the bed (a rain fill to
        fill.height released no more)."""
        p = self.particles
        if n < len(p.d):
            self.particles = Particles(p.x, p.d[:n], p.species[:n])
            self._count_inserted()

    def cut(self, load: np.ndarray) -> None:
        """The vessel's mesh for the gas and the decomposition, in slabs holding equal
        shares of `load` (the particles' coordinates along the slab axis)."""
        from fem_gas.mesh_io import read_msh

        self.gas_mesh = read_msh(self.geometry.path, self.comm, slab_axis=self.slab_axis(),
                                 slab_load=load)

    def slab_axis(self) -> int:
        """The decomposition's slabs are cut across the horizontal axis along which the
        fill spreads widest, at the quantiles of the particles' positions on it."""
        vertical = int(np.argmax(np.abs(self.scene.vessel.gravity)))
        spread = np.ptp(self.particles.x, axis=0)
        return max((a for a in range(3) if a != vertical), key=lambda a: spread[a])

    def simulation(self):
        from dem_core import Simulation
        from dem_core.parallel import DistributedSimulation
        from dem_core.spatial_order import sort_interval

        s = self.scene
        kwargs = dict(gravity=tuple(s.vessel.gravity), overlap_limit=s.contact.overlap_limit,
                      rotation=s.contact.rotation)
        if self.comm.size == 1:  # (serial, with gas too: the coupling needs no partition)
            sim = Simulation(self.contact, **kwargs)
        else:
            from coupling.partition import MeshPartition

            sim = DistributedSimulation(MeshPartition(self.gas_mesh), self.contact, **kwargs)
        sim.dt = self.dem_dt
        sim.sort_every = sort_interval(len(self.particles.d))
        walls = [b.group for b in s.boundaries if b.particles == "wall"]
        planes = self.geometry.box_planes(walls)  # (a box's walls: its faces' planes)
        for point, normal in planes or []:
            sim.add_plane(point, normal)
        if walls and planes is None:
            sim.add_surface(self.geometry.surface(walls))
        # an open boundary is a wall until it opens: its closure, switched off then
        self.closures = {b.group: sim.add_surface(self.geometry.surface([b.group]))
                         for b in s.boundaries if b.particles == "open"}
        return sim

    def _densities(self, species: np.ndarray) -> np.ndarray:
        s = self.scene
        return np.array([density_of(s, k) for k in range(len(s.species))])[species]

    def add_particles(self, rows: np.ndarray, x: np.ndarray, v: np.ndarray | None = None) -> None:
        """The particles `rows` of self.particles at x (velocities v), collectively."""
        p, s = self.particles, self.scene
        material = [s.species[k].material for k in p.species[rows]]
        kw = {"replicated": True} if self.comm.size > 1 else {}
        v = None if v is None else np.broadcast_to(v, x.shape)
        self.sim.add_particles(x, 0.5 * p.d[rows], self._densities(p.species[rows]), v,
                               ids=rows, material=material, **kw)

    def _dem_dt(self) -> float:
        """t_c / contact.dt_fraction for the lightest particle of each species, among
        themselves and with the walls (all of them: a rain fill's later layers too),
        from a throw-away simulation holding just those."""
        from dem_core import Simulation

        p = self.particles
        rows = [int(np.flatnonzero(p.species == k)[np.argmin(p.d[p.species == k])])
                for k in np.unique(p.species)]
        probe = Simulation(self.contact)
        probe.add_plane((0.0, 0.0, 0.0), (0.0, 1.0, 0.0))  # the walls' material
        x = np.column_stack([10.0 * p.d.max() * np.arange(1, len(rows) + 1),
                             np.ones(len(rows)), np.zeros(len(rows))])
        probe.add_particles(x, 0.5 * p.d[rows], self._densities(p.species[rows]),
                            material=[self.scene.species[p.species[r]].material for r in rows])
        return probe.default_dt(self.scene.contact.dt_fraction)

    # -- the run ----------------------------------------------------------------------
    def couple(self, t0: float, restart: dict | None = None, fields: dict | None = None,
               timing: dict | None = None) -> None:
        """The gas on (or back on, from a checkpoint's state `restart`), its timing so far
        `timing` (gas_timing()); the run then ends at the gas step nearest run.duration
        and, coupled, checkpoints every checkpoint_every's worth of gas steps."""
        from gasgrain.bed.gas import coupled_gas

        self.coupled, hold = coupled_gas(self, lambda: self.sim.time - t0, restart, fields)
        for part, values in (timing or {}).items():
            for k, v in values.items():
                setattr(self.coupled.timing if part == "loop" else self.coupled.gas.timing, k, v)
        gas_dt, o = self.coupled.gas_dt, self.scene.output
        self.last_gas_step = self.coupled.steps + round(
            (self.scene.run.duration - (self.sim.time - t0)) / gas_dt)
        self.checkpoint_steps = max(1, round(o.checkpoint_every / gas_dt)) \
            if o.checkpoint_every else 0
        self.holds_forces = hold
        self.comm.Barrier()  # (the run folder exists before the writers open files in it)
        self.gas_writer = (self.coupled.gas.writer(self.out / "gas") if self.scene.output.paraview
                           else outputs.NoFiles())
        self.say(f"  gas on at t = {self.sim.time - t0:.3g} s: gas step "
                 f"{self.coupled.gas_dt * 1e3:.3g} ms, forces "
                 f"{'held' if hold else 're-evaluated'} over it", flush=True)

    def _bed_figures(self, settling: dict) -> None:
        """The settled bed's span along -gravity (the vessel's bottom, the bed's top) and,
        with gas, its void fraction, into `settling` (a checkpoint keeps them)."""
        if "bed_span" not in settling:
            settling["bed_span"] = [self.geometry.extent_along(self.up)[0],
                                    bed_top(self.sim.positions, self.sim.radii, self.up,
                                            self.comm)]
        if self.scene.gas is not None:
            settling["bed_void"] = self.bed_void = self._void(settling)

    def _void(self, settling: dict) -> float:
        """The settled bed's void fraction: bed_void, or the record's, or measured."""
        if self.bed_void is not None:
            return self.bed_void
        if "bed_void" in settling:
            return settling["bed_void"]
        from gasgrain.bed.fill_height import VolumeBelow

        below = VolumeBelow(self.geometry, self.up)(settling["bed_span"][1])
        return 1.0 - self.inserted_volume / below

    def gas_timing(self) -> dict:
        """The coupled phase's timing so far: the loop's and the gas solver's."""
        return {"loop": asdict(self.coupled.timing), "gas": asdict(self.coupled.gas.timing)}

    def _settled(self) -> tuple[dict, dict]:
        """(what the settling did, the settled bed): from the cache when a run of the
        same bed made it, else settled here (and kept)."""
        path = None
        if self.cache is not None:
            path = self.cache / f"bed_{settled.settled_key(self.scene, self.geometry.path)}.npz"
            if path.is_file():
                bed, record = settled.load(path)
                self.keep_first(record.get("inserted", len(self.particles.d)))
                self.say(f"  the settled bed from {path}", flush=True)
                return {**record, "from_cache": str(path)}, bed
        settling = settle(self)
        bed = settled.capture(self.sim, self.comm)
        if path is not None:
            settled.save(path, bed, settling, self.comm)
        return {**settling, "from_cache": None}, bed

    def start_coupled(self) -> None:
        """The settled bed in a fresh simulation with the gas on: where the run phase
        starts (gasgrain.plan times a few of its steps)."""
        settling, bed = self._settled()
        self._restart_from(bed)
        self._bed_figures(settling)
        self.couple(self.sim.time)

    def _restart_from(self, bed: dict) -> None:
        """A fresh simulation holding the settled bed at rest, with its springs."""
        self.sim = self.simulation()
        self.add_particles(bed["ids"], bed["x"])
        self.sim.set_contact_history(bed["history"])
        if self.sim.sort_every:  # (the rows in the fill's order: neighbours far apart)
            self.sim.sort_spatially()
        self.outlets = Outlets(self.scene, self.geometry, self.sim)

    def _resume(self, state: dict, record: dict) -> tuple[dict, resume.Timeline]:
        """Back where the checkpoint was taken: its particles (and gas), the boundaries
        it had opened, the open boundaries' tallies."""
        line = resume.restored_timeline(record)
        self.keep_first(record["settling"].get("inserted", len(self.particles.d)))
        if line.rebalances:  # the slabs the run was last cut in
            self.slab_load = self.comm.bcast(state.get("slab_load"))
            self.cut(self.slab_load)
        self.rebuild(line, (record["left_mass"], record["left_count"]))
        if record["gas_on"]:
            self.bed_void = self._void(record["settling"])
            self.keep_gas_frames(float(state["clock"][0]) - line.t0)
            self.couple(line.t0, restart=state, timing=record.get("gas_timing"))
        else:
            dem_state.restore(self.sim, state)
        if self.comm.rank == 0 and "frame_x" in state:
            self.frames = [resume.frame_of(state)]
        self.say(f"  resumed from its checkpoint at t = {self.sim.time - line.t0:.3g} s",
                 flush=True)
        return record["settling"], line

    def keep_gas_frames(self, tau: float) -> None:
        """The gas's ParaView files so far kept in gas_to_<tau>s/ (a writer on a new
        solver starts gas/ afresh)."""
        if self.comm.rank == 0 and (self.out / "gas").exists():
            (self.out / "gas").rename(self.out / f"gas_to_{tau:.6g}s")
        self.comm.Barrier()

    def rebuild(self, line: resume.Timeline, tallies: tuple[dict, dict]) -> None:
        """A fresh simulation of the vessel's walls, the boundaries `line` opened open,
        with the open boundaries' tallies so far (mass, count per group)."""
        self.sim = self.simulation()
        for group in line.opened:
            self.sim.set_surface_active(self.closures[group], False)
        self.outlets = Outlets(self.scene, self.geometry, self.sim)
        self.outlets.mass, self.outlets.count = tallies

    def run(self) -> dict:
        state, record = checkpoint.read_common(self.out, resume.NAME, self.comm)
        if state is None:
            settling, bed = self._settled()
            self._restart_from(bed)
            settling["imbalance_settled"] = imbalance(self.sim, self.comm)
            line = resume.Timeline.start(self.scene, self.sim.time)
        else:
            settling, line = self._resume(state, record)
        self._bed_figures(settling)
        s = self.scene
        root = self.comm.rank == 0
        series = ProbeSeries(s, self.out / "probes.csv" if root else None, self.sim, self.outlets,
                             self.particles.species, float(self.particles.d.max()),
                             rows=record.get("rows", []), bed_span=settling.get("bed_span"))
        series.walls_window = record.get("walls_window", [0.0, 0])
        if self.coupled is not None:
            series.attach_gas(self.coupled.gas)
        if state is None:  # the settled bed's sample, then from output.sample_start on
            outputs.snapshot(self, 0.0, line.snapshots)
            series.sample(0.0)
            line.next_sample = s.output.sample_start or s.output.sample_every
        half = 0.5 * self.sim.dt  # (the DEM step stays as it is)
        opens = {b.group: b.open_at for b in s.boundaries
                 if b.particles == "open" and b.group not in line.opened}
        while not self._ended(tau := self.sim.time - line.t0):
            for group, at in list(opens.items()):
                if tau >= at - half:
                    self.sim.set_surface_active(self.closures[group], False)
                    line.opened.append(group)
                    del opens[group]
            if s.gas is not None and self.coupled is None and tau >= s.gas.start - half:
                self.couple(line.t0)
                series.attach_gas(self.coupled.gas)
            self._advance(tau, line, series, opens)
            self._after_step(self.sim.time - line.t0, line, series, settling)
        tau = self.sim.time - line.t0
        if series.rows[-1][0] < tau - half:  # the end, sampled too
            series.sample(tau)
        outputs.snapshot(self, tau, line.snapshots)
        if self.coupled is not None:
            o = s.output
            if not o.gas_every or line.next_gas - o.gas_every < tau - half:
                self.gas_writer.write()  # the end, unless just written
            self.gas_writer.close()
        series.close()
        self.series = series  # (its rows at full precision: probes.csv keeps 9 digits)
        summary = outputs.summary(self, settling, series, line)
        if root:  # (the summary first: a kill between the two leaves a finished run)
            (self.out / "summary.json").write_text(json.dumps(summary, indent=1))
        checkpoint.remove(self.out, resume.NAME, self.comm, keep_last=False)
        if root and s.output.paraview:
            outputs.figures(self, series, summary)
        return summary

    def _ended(self, tau: float) -> bool:
        """At run.duration: coupled, at the gas step nearest it."""
        if self.coupled is not None:
            return self.coupled.steps >= self.last_gas_step
        return tau >= self.scene.run.duration - 0.5 * self.sim.dt

    def _advance(self, tau: float, line: resume.Timeline, series: ProbeSeries,
                 opens: dict) -> None:
        """One gas step, or the DEM alone up to the next thing due."""
        s, sim = self.scene, self.sim
        if self.coupled is not None:
            done = self.coupled.timing.particle_steps
            self.coupled.step()
            if sim.time - line.t0 > line.next_sample - s.output.sample_every:
                series.accumulate()  # (wall loads: the mean over the sample's interval)
            if self.report is not None:
                self.report(self.coupled.gas_dt, self.coupled.timing.particle_steps - done)
            return
        events = [line.next_sample, line.next_checkpoint, s.run.duration, *opens.values()]
        if s.gas is not None:
            events.append(s.gas.start)
        until = min(e for e in events if e > tau + 0.5 * sim.dt)
        n = max(1, int(round((until - tau) / sim.dt)))
        sim.step(n)
        self.outlets.remove()
        if self.report is not None:
            self.report(n * sim.dt, n * sim.n_particles)

    def _after_step(self, tau: float, line: resume.Timeline, series: ProbeSeries,
                    settling: dict) -> None:
        """What falls due at tau: a sample, a particle snapshot, a gas frame, a
        checkpoint, a progress line."""
        o, half = self.scene.output, 0.5 * self.sim.dt
        if tau >= line.next_sample - half:
            series.sample(tau)
            line.next_sample += o.sample_every
            limit, ending = self.scene.run.rebalance_above, self._ended(tau)
            if self.comm.size > 1 and limit and not ending and \
                    imbalance(self.sim, self.comm) > max(limit, rebalance.AGAIN * line.balanced):
                rebalance.repartition(self, line, series)
        if tau >= line.next_snapshot - half:
            outputs.snapshot(self, tau, line.snapshots)
            line.next_snapshot += o.particles_every
        if self.coupled is not None and o.gas_every and tau >= line.next_gas - half:
            self.gas_writer.write()
            line.next_gas += o.gas_every
        if self.coupled is not None:  # (a checkpoint rebuilds the neighbour list: on set steps)
            due = self.checkpoint_steps and self.coupled.steps % self.checkpoint_steps == 0
        else:
            due = tau >= line.next_checkpoint - half
            if due:
                line.next_checkpoint += o.checkpoint_every
        if due and not self._ended(tau):
            resume.save(self, line, series, settling)
        if tau >= line.report:
            self.say(f"  t = {tau:.3g} / {self.scene.run.duration:g} s, {self.count()} "
                     f"particles", flush=True)
            line.report += self.scene.run.duration / 10

    # -- outputs ----------------------------------------------------------------------
    def wall_s(self, line: resume.Timeline) -> float:
        """The run's wall time so far: this process's and, resumed, the runs' before."""
        return line.wall_s + time.perf_counter() - self.wall0

    def cpu_s(self, line: resume.Timeline) -> float:
        """This rank's CPU time of the run so far (what other processes' load does not
        inflate), resumed runs' included."""
        return line.cpu_s + time.process_time() - self.cpu0

    def count(self) -> int:
        return self.comm.allreduce(self.sim.n_particles, op=MPI.SUM)
