"""A DEM-only simulation: particles, walls, gravity and the time loop."""

from __future__ import annotations

import math
import warnings
from typing import Callable

import numpy as np

from dem_core import _core
from dem_core.contact import ContactLaw, ContactModel
from dem_core.contact_history import ContactHistory
from dem_core.spatial_order import SpatialSorting
from dem_core.surfaces import TriangleSurface


#: Drag laws of the core (paper Eq. 8 and the common closures), by name.
DRAG_LAWS = {"di_felice": 0, "gidaspow": 1, "beetstra": 2}


def fine_drag(law: str, slip, gas_fraction: float, diameter: float, density: float,
              viscosity: float) -> np.ndarray:
    """The drag law's force on one particle of `diameter` [N] at gas-minus-particle
    velocity `slip` (3,) and local gas fraction (the core's own function)."""
    if law not in DRAG_LAWS:
        raise ValueError(f"drag law {law!r} is unknown; use one of {sorted(DRAG_LAWS)}")
    return np.asarray(_core.DemSystem.fine_drag(DRAG_LAWS[law], np.asarray(slip, float),
                                                gas_fraction, diameter, density, viscosity))


def rebound_error_bound(law: str, dt_over_tc: float, e: float) -> float:
    """The worst relative rebound error of an impact at dt = dt_over_tc x t_c: linear law
    REBOUND_ERROR_PER_STEP (dt/t_c)/e (benchmarks/contact_rebound.py), Hertz-Mindlin
    HERTZ_REBOUND_ERROR_PER_STEP (dt/t_c)(1 - e)/e."""
    if law == "hertz_mindlin":
        return HERTZ_REBOUND_ERROR_PER_STEP * dt_over_tc * (1.0 - e) / e
    return REBOUND_ERROR_PER_STEP * dt_over_tc / e


class TimeStepWarning(UserWarning):
    """The time step is too large for the stiffest contact to be resolved."""


class InstabilityError(RuntimeError):
    """The stability monitor stopped a run that was going unstable (before any NaN)."""


#: Default time step as a fraction of the contact time, and the warning threshold.
DT_FRACTION_DEFAULT = 20.0
DT_FRACTION_WARN = 10.0
#: Hertz-Mindlin: the default step is also at most this fraction of the Rayleigh time
#: of the smallest particle (the bound LIGGGHTS and EDEM users apply), and a step
#: beyond RAYLEIGH_FRACTION_WARN of it warns.
RAYLEIGH_FRACTION_DEFAULT = 0.2
RAYLEIGH_FRACTION_WARN = 0.4
#: The worst head-on rebound error over contact-onset phases is about this x
#: (dt / t_c) / e (fit to benchmarks/contact_rebound.py: 0.38-0.41 at e = 0.1 and 0.5
#: for t_c/10 ... t_c/50, 0.09 at e = 0.9), so the t_c/20 default keeps e = 0.5 within
#: 4.2 % but leaves e = 0.1 at 19 %. A step predicted beyond REBOUND_TOLERANCE warns.
REBOUND_ERROR_PER_STEP = 0.42
REBOUND_TOLERANCE = 0.05
#: Hertz-Mindlin: the worst rebound error is about this x (dt / t_c) (1 - e) / e (fit to
#: head-on wall impacts at ten onset phases, t_c/20 and t_c/40, e = 0.1-0.9: 0.22-0.38,
#: tests/dem_core/test_hertz_impact.py checks the bound).
HERTZ_REBOUND_ERROR_PER_STEP = 0.40
#: Default Verlet skin as a fraction of the largest diameter.
SKIN_FRACTION_DEFAULT = 0.1
#: Default stability monitor: stop when an overlap exceeds this fraction of the
#: smaller diameter. Stable runs of the paper's beds stay below ~3 % (k = 10^4 N/m,
#: impacts at 2 m/s); the contact law means nothing long before 25 %.
OVERLAP_LIMIT_DEFAULT = 0.25


class Simulation(SpatialSorting):
    """Spheres under gravity with planes and triangle walls.

    Arrays (``positions``, ``velocities``, ...) are numpy views of the C++ storage,
    shape (n, 3) or (n,), writable, and valid until particles are next added; call
    ``invalidate()`` after writing to them. Rows keep insertion order unless
    ``sort_every`` is set (dem_core.spatial_order: rows sorted in space at intervals,
    as scenes do for large beds); ``ids`` are the stable global identifiers, and
    ``rows_of(ids)`` finds their rows.

    contact: a ContactModel (materials, law, rolling resistance) or a ContactLaw (the
        paper's linear law for one material); default ContactLaw().
    dt: time step [s]; None picks t_c / 20 for the lightest particle pair when the
        first step runs (Hertz-Mindlin: t_c at the model's impact velocity, and at most
        0.2 of the smallest particle's Rayleigh time). A dt above t_c / 10 warns
        (TimeStepWarning), and so does, for the linear law, one whose rebounds may be
        off by over 5 % at the contacts' restitution, and for Hertz-Mindlin one above
        0.4 of the Rayleigh time.
    skin: Verlet skin [m]; None picks 0.1 x the largest diameter.
    overlap_limit: the stability monitor stops a step whose largest overlap exceeds
        this fraction of the smaller diameter (InstabilityError; 0 turns it off).
    rotation: with friction, whether the particles spin (torques integrated; the
        default). Off, they slide without rolling, and the torque work is skipped.
        Without friction there is no torque and nothing spins either way.
    """

    def __init__(self, contact: ContactModel | ContactLaw | None = None,
                 gravity=(0.0, -9.81, 0.0), dt: float | None = None,
                 skin: float | None = None,
                 overlap_limit: float = OVERLAP_LIMIT_DEFAULT, rotation: bool = True) -> None:
        self.contact = contact or ContactLaw()
        self.contact_model: ContactModel = (self.contact.model() if isinstance(self.contact, ContactLaw)
                                            else self.contact)
        if not isinstance(self.contact_model, ContactModel):
            raise ValueError(f"contact must be a ContactModel or a ContactLaw, got {contact!r}")
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be three finite numbers (m/s^2), got {gravity!r}")
        self._dt_auto = dt is None
        self._skin_auto = skin is None
        self._core = _core.DemSystem(self.contact_model.to_core(), g,
                                     1.0 if dt is None else float(dt),
                                     0.0 if skin is None else float(skin))
        if not 0.0 <= overlap_limit < 1.0:
            raise ValueError(f"overlap_limit must lie in [0, 1) (fraction of a diameter; "
                             f"0: off), got {overlap_limit}")
        self._core.overlap_limit = float(overlap_limit)
        self._core.rotation = bool(rotation)
        self._planes: list[tuple[np.ndarray, np.ndarray]] = []  # (point, unit normal)
        self._surfaces = 0  # triangle walls added
        self._wall_materials: set[int] = set()  # materials of the walls added
        self._checked_n = -1

    # -- building the scene -------------------------------------------------------
    def add_particles(self, positions, radius, density=None, velocities=None,
                      ids=None, material=None) -> np.ndarray:
        """Add spheres; `radius` and `density` are scalars or per-particle arrays.
        `material` is a material name or index, or one per particle (default: the
        first material); `density` defaults to each particle's material density.
        `ids` keeps the global ids of spheres re-created from elsewhere (a checkpoint,
        another rank); by default new ids are drawn. Returns the new particles' ids."""
        x = np.atleast_2d(np.asarray(positions, dtype=float))
        if x.ndim != 2 or x.shape[1] != 3:
            raise ValueError(f"positions must have shape (n, 3), got {x.shape}")
        n = len(x)
        v = np.zeros_like(x) if velocities is None else np.asarray(velocities, dtype=float)
        if v.shape != x.shape:
            raise ValueError(f"velocities must have shape {x.shape}, got {v.shape}")
        r = np.broadcast_to(np.asarray(radius, dtype=float), (n,))
        mat = self._material_indices(material, n)
        rho = np.broadcast_to(np.asarray(self._densities_of(mat) if density is None else density,
                                         dtype=float), (n,))
        for name, a in (("positions", x), ("velocities", v), ("radius", r), ("density", rho)):
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{name} holds NaN or inf")
        if n and r.min() <= 0:
            raise ValueError(f"radius must be > 0 (m); got min {r.min()}")
        if n and rho.min() <= 0:
            raise ValueError(f"density must be > 0 (kg/m^3); got min {rho.min()}")
        given = [] if ids is None else np.asarray(ids, dtype=np.int64).ravel()
        if ids is not None:
            if len(given) != n:
                raise ValueError(f"ids must have one entry per particle ({n}), got {len(given)}")
            if len(np.unique(given)) != n or np.isin(given, self.ids).any():
                raise ValueError("ids must be unique and not already in the simulation")
        first = self._core.add_particles(x.T, v.T, np.ascontiguousarray(r),
                                         np.ascontiguousarray(rho), list(given), list(mat))
        return self.ids[first:].copy()

    def _material_indices(self, material, n: int) -> np.ndarray:
        """Material rows for n particles from a name, an index, or one per particle."""
        model = self.contact_model
        items = [material] if material is None or np.ndim(material) == 0 else list(material)
        if len(items) not in (1, n):
            raise ValueError(f"material must be one name or one per particle ({n}), got {len(items)}")
        index = {}
        for item in set(items):
            if isinstance(item, (int, np.integer)) and not isinstance(item, bool):
                if not 0 <= item < len(model.materials):
                    raise ValueError(f"material index {item} is out of range: there are "
                                     f"{len(model.materials)} materials")
                index[item] = int(item)
            else:
                index[item] = model.material_index(item)
        return np.broadcast_to(np.array([index[i] for i in items], dtype=np.int32), (n,))

    def _densities_of(self, materials: np.ndarray) -> np.ndarray:
        """Each particle's material density (add_particles without a density)."""
        densities = [m.density for m in self.contact_model.materials]
        missing = sorted({self.contact_model.materials[k].name for k in set(materials.tolist())
                          if densities[k] is None})
        if missing:
            raise ValueError(f"add_particles has no density and material(s) {missing} set none: "
                             f"give density= or the material's density")
        return np.array([densities[k] for k in materials], dtype=float)

    def _wall_material(self, material) -> int:
        model = self.contact_model
        index = model.material_index(model.wall_material if material is None else material)
        self._wall_materials.add(index)
        return index

    def remove_particles(self, rows) -> int:
        """Remove particles by row index or boolean mask (e.g. those that left through an
        outlet); their contacts end, the others keep theirs. Returns how many went."""
        rows = np.asarray(rows)
        if rows.dtype == bool:
            if rows.shape != (self.n_particles,):
                raise ValueError(f"mask must have one entry per particle ({self.n_particles})")
            rows = np.flatnonzero(rows)
        return self._core.remove_particles([int(i) for i in rows])

    def largest_overlap(self) -> tuple[float, int]:
        """Largest overlap / smaller diameter over all contacts at the current state,
        and the id of a particle that has it (-1 without contacts)."""
        ratio, row = self._core.largest_overlap()
        return float(ratio), int(self.ids[row]) if row >= 0 else -1

    def add_plane(self, point, normal, material: str | None = None) -> None:
        """An infinite plane wall; `normal` points to the side the particles are on.
        `material`: the wall's (default: the contact model's wall material)."""
        point, normal = np.asarray(point, float), np.asarray(normal, float)
        self._core.add_plane(point, normal, self._wall_material(material))
        self._planes.append((point, normal / np.linalg.norm(normal)))

    def add_box(self, lo, hi, material: str | None = None) -> None:
        """Six planes enclosing the box [lo, hi], all of one material."""
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
            raise ValueError(f"box needs lo < hi in every axis, got lo={lo}, hi={hi}")
        for axis in range(3):
            e = np.eye(3)[axis]
            self.add_plane(lo, e, material)
            self.add_plane(hi, -e, material)

    def add_surface(self, surface: TriangleSurface, material: str | None = None) -> int:
        """A triangulated wall (see TriangleSurface.from_file for gmsh/meshio files);
        returns its index for set_surface_active."""
        self._core.add_mesh(surface._core, self._wall_material(material))
        self._surfaces += 1
        return self._surfaces - 1

    def set_surface_active(self, index: int, active: bool) -> None:
        """Switch a triangulated wall off (it touches nothing: an orifice's closure
        taken away) or back on."""
        if not 0 <= index < self._surfaces:
            raise ValueError(f"no triangle wall {index}: this simulation has {self._surfaces}")
        self._core.set_mesh_active(index, active)

    def invalidate(self) -> None:
        """Recompute forces and neighbours before the next step (after editing arrays)."""
        self._core.invalidate()

    def contact_history(self) -> ContactHistory:
        """The springs (tangential, rolling) of all current contacts, keyed by particle ids."""
        pair_ids, pair_springs = self._core.pair_history()
        return ContactHistory(pair_ids, pair_springs, *self._core.wall_history())

    def set_contact_history(self, history: ContactHistory) -> None:
        """Give contacts their springs back (after a restart, or after particles were
        re-created in another order or on another rank). Pair springs are matched by
        the ids of both particles at the next neighbour-list build."""
        self._core.set_pair_history(history.pair_ids, history.pair_springs)
        self._core.set_wall_history(history.wall_ids, history.wall_keys,
                                    history.wall_springs, history.wall_normals)

    def restore_forces(self, forces, torques) -> None:
        """Put back the forces and torques of the last step (from a checkpoint or a
        hand-over) so that the run continues exactly: Verlet evaluates damping with
        half-step velocities, which a recomputation from the stored (full-step)
        velocities cannot reproduce. Call after the particles and their history are in."""
        f, t = np.asarray(forces, float), np.asarray(torques, float)
        if f.shape != self.forces.shape or t.shape != self.torques.shape:
            raise ValueError(f"forces and torques must have shape {self.forces.shape}")
        # settle dt and skin first (changing the skin drops forces); no force evaluation
        self._check_step(initial_overlaps=False)
        self.forces[:] = f
        self.torques[:] = t
        self._core.set_forces_current()

    # -- gas forces ---------------------------------------------------------------------
    def enable_gas(self, drag: str = "di_felice", density: float = 1.2,
                   viscosity: float = 1.8e-5, pressure_gradient: bool = True,
                   hold_forces: bool = False) -> None:
        """Add gas forces to every step: drag(u_gas - v) - V grad p, with the gas state
        at each particle in gas_velocity, gas_fraction, pressure_gradient (set by the
        coupling; quiescent gas, eps = 1 by default) and the coarse-grain scale
        s = d / d_fine in drag_scale (1: resolved). The force applied is in gas_force.
        pressure_gradient=False leaves out -V grad p (the coupling then does not
        interpolate grad p either). hold_forces=True applies the force evaluated at the
        last refresh_gas_forces() (each coupling) unchanged at every step until the
        next, instead of re-evaluating the drag with each step's velocity."""
        if drag not in DRAG_LAWS:
            raise ValueError(f"drag law {drag!r} is unknown; use one of {sorted(DRAG_LAWS)}")
        self._core.enable_gas(DRAG_LAWS[drag], float(density), float(viscosity),
                              bool(pressure_gradient), bool(hold_forces))

    @property
    def pressure_gradient_force(self) -> bool:
        """Whether the gas forces include -V grad p (enable_gas)."""
        return bool(self._core.gas_pressure_gradient)

    @property
    def gas_forces_held(self) -> bool:
        """Whether the gas forces are held between couplings (enable_gas)."""
        return bool(self._core.gas_forces_held)

    def wall_loads(self) -> np.ndarray:
        """Force the particles exert on each wall at the last force evaluation [N],
        (walls, 3): planes in the order added (add_box: x lo, x hi, y lo, y hi, z lo,
        z hi), then triangle surfaces."""
        return np.asarray(self._core.wall_loads()).reshape(-1, 3)

    @property
    def gas_enabled(self) -> bool:
        return bool(self._core.gas_on)

    def refresh_gas_forces(self) -> None:
        """Recompute the gas forces after writing gas_velocity, gas_fraction,
        pressure_gradient or drag_scale (contact forces are kept: cheap)."""
        self._check_step()
        self._core.refresh_gas_forces()

    def _gas(self, what: str) -> np.ndarray:
        if not self._core.gas_on:
            raise RuntimeError("gas forces are off; call enable_gas() first")
        return self._core.gas_view(what)[:self.n_particles]

    @property
    def gas_velocity(self) -> np.ndarray:
        return self._gas("velocity")

    @property
    def gas_fraction(self) -> np.ndarray:
        return self._gas("fraction")

    @property
    def pressure_gradient(self) -> np.ndarray:
        return self._gas("pressure_gradient")

    @property
    def drag_scale(self) -> np.ndarray:
        return self._gas("scale")

    @property
    def gas_force(self) -> np.ndarray:
        return self._gas("force")

    # -- time step ------------------------------------------------------------------
    def _lightest(self) -> tuple[np.ndarray, np.ndarray]:
        """Per material, the smallest particle mass and radius (inf where none)."""
        k = len(self.contact_model.materials)
        mat = self.materials
        masses = np.array([self.masses[mat == a].min(initial=np.inf) for a in range(k)])
        radii = np.array([self.radii[mat == a].min(initial=np.inf) for a in range(k)])
        return masses, radii

    def contact_time(self) -> float:
        """The shortest contact duration among the particles' material pairs, each for
        its lightest pair (two of the lightest particles: m_eff = m_min / 2), and their
        contacts with the walls' materials (m_eff = m_min)."""
        masses, radii = self._lightest()
        present = np.flatnonzero(np.isfinite(masses))
        if len(present) == 0:
            raise ValueError("contact_time needs particles")
        model, names = self.contact_model, [m.name for m in self.contact_model.materials]
        times = []
        for a in present:
            for b in present[present >= a]:
                ma, mb, ra, rb = masses[a], masses[b], radii[a], radii[b]
                m_eff = 0.5 * ma if a == b else ma * mb / (ma + mb)
                times.append(model.contact_time(m_eff, ra * rb / (ra + rb), names[a], names[b]))
            for w in self._wall_materials:  # a wall: m* = m, R* = r
                times.append(model.contact_time(masses[a], radii[a], names[a], names[w]))
        return min(times)

    def default_dt(self, fraction: float = DT_FRACTION_DEFAULT, tc: float | None = None) -> float:
        """t_c / fraction (tc: the contact time, default contact_time()); Hertz-Mindlin:
        at most RAYLEIGH_FRACTION_DEFAULT of the Rayleigh time."""
        tc = self.contact_time() if tc is None else tc
        if self.contact_model.law != "hertz_mindlin":
            return tc / fraction
        return min(tc / fraction, RAYLEIGH_FRACTION_DEFAULT * self.rayleigh_time())

    def _smallest_restitution(self) -> float:
        """The lowest restitution among the material pairs present (overrides included)."""
        model = self.contact_model
        present = [model.materials[a].name for a in np.flatnonzero(np.isfinite(self._lightest()[0]))]
        walls = [model.materials[w].name for w in self._wall_materials]
        return min(model.pair(a, b)["restitution"] for a in present for b in present + walls)

    def rayleigh_time(self) -> float:
        """Hertz-Mindlin: the Rayleigh time of the smallest particle of each material
        (the shortest), the other bound on the time step."""
        masses, radii = self._lightest()
        model = self.contact_model
        return min(model.rayleigh_time(radii[a], 3.0 * masses[a] / (4.0 * np.pi * radii[a] ** 3),
                                       model.materials[a].name)
                   for a in np.flatnonzero(np.isfinite(masses)))

    def _check_step(self, initial_overlaps: bool = True) -> None:
        if self.n_particles == self._checked_n or self.n_particles == 0:
            return
        self._set_dt_and_skin(self.contact_time(), float(self.radii.max()))
        self._check_placement(initial_overlaps)
        self._checked_n = self.n_particles  # checked: not again until particles change

    def _set_dt_and_skin(self, tc: float, r_max: float) -> None:
        """The automatic dt (t_c / 20) and skin (0.1 d_max), or a warning about a dt
        beyond t_c / 10 or one whose rebounds are off by more than REBOUND_TOLERANCE,
        for contact time tc and largest radius r_max."""
        hertz = self.contact_model.law == "hertz_mindlin"
        t_rayleigh = self.rayleigh_time() if hertz else np.inf
        if self._dt_auto:
            self._core.dt = self.default_dt(tc=tc)
        e = self._smallest_restitution()
        rebound_error = rebound_error_bound(self.contact_model.law, self.dt / tc, e)
        if self.dt > RAYLEIGH_FRACTION_WARN * t_rayleigh:
            warnings.warn(f"dt = {self.dt:.3g} s exceeds {RAYLEIGH_FRACTION_WARN:g} of the "
                          f"Rayleigh time {t_rayleigh:.3g} s of the smallest particle; use dt <= "
                          f"{RAYLEIGH_FRACTION_DEFAULT * t_rayleigh:.3g} s", TimeStepWarning,
                          stacklevel=3)
        elif self.dt > tc / DT_FRACTION_WARN:
            warnings.warn(f"dt = {self.dt:.3g} s exceeds t_c/{DT_FRACTION_WARN:g} = "
                          f"{tc / DT_FRACTION_WARN:.3g} s (t_c = {tc:.3g} s): contacts are "
                          f"under-resolved; use dt <= t_c/{DT_FRACTION_DEFAULT:g}",
                          TimeStepWarning, stacklevel=3)
        elif rebound_error > REBOUND_TOLERANCE:
            needed = math.ceil(rebound_error / REBOUND_TOLERANCE * tc / self.dt)
            warnings.warn(f"dt = t_c/{tc / self.dt:.3g} with restitution {e:g}: a rebound "
                          f"may be off by up to {100 * rebound_error:.0f} % (see "
                          f"rebound_error_bound); for {100 * REBOUND_TOLERANCE:.0f} % use "
                          f"dt <= t_c/{needed}", TimeStepWarning, stacklevel=3)
        if self._skin_auto:
            self._core.skin = SKIN_FRACTION_DEFAULT * 2.0 * r_max

    def _check_placement(self, initial_overlaps: bool) -> None:
        """No centre behind a plane wall, no overlap beyond the limit."""
        for k, (point, normal) in enumerate(self._planes):
            behind = (self.positions - point) @ normal < 0.0
            if behind.any():
                i = int(np.argmax(behind))
                raise ValueError(
                    f"{int(behind.sum())} particles lie outside the domain, behind plane wall "
                    f"{k} (point {point.tolist()}, normal {normal.tolist()}), e.g. id "
                    f"{int(self.ids[i])} at {np.round(self.positions[i], 6).tolist()}; place "
                    f"every centre on the side the normal points to")
        if initial_overlaps and self.overlap_limit > 0:
            ratio, pid = self.largest_overlap()
            if ratio > self.overlap_limit:
                raise ValueError(
                    f"before step {self.steps + 1}: particle id {pid} overlaps another "
                    f"particle or a wall by {100 * ratio:.0f} % of a diameter (overlap_limit "
                    f"{100 * self.overlap_limit:.0f} %): the packing is not a valid start; "
                    f"separate the particles (or set overlap_limit=0 to let them push apart)")

    # -- running ------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance n time steps."""
        if n < 0:
            raise ValueError(f"step count must be >= 0, got {n}")
        self._check_step()
        self._advance(int(n))

    def _advance(self, n: int) -> None:
        while True:  # (n = 0 still makes the core prepare its forces)
            chunk = self._steps_to_sort(n)
            try:
                self._core.step(chunk)
            except _core.UnstableError as e:
                raise InstabilityError(
                    f"at step {self.steps + 1} (t = {self.time:.6g} s): {e}; a force that "
                    f"was NaN (given gas state, edited arrays) or a time step beyond the "
                    f"stability limit") from None
            self._check_stable()
            n -= chunk
            if self._sort_due():
                self.sort_spatially()
            if n <= 0:
                return

    def _check_stable(self) -> None:
        if not (np.isfinite(self.positions).all() and np.isfinite(self.velocities).all()):
            bad = ~(np.isfinite(self.positions).all(axis=1) & np.isfinite(self.velocities).all(axis=1))
            raise InstabilityError(
                f"at step {self.steps} (t = {self.time:.6g} s) {int(bad.sum())} particles "
                f"(e.g. id {int(self.ids[np.argmax(bad)])}) have NaN or inf positions or "
                f"velocities: a force that was NaN (given gas state, added arrays) or a "
                f"time step beyond the stability limit")
        if not self._core.overlap_exceeded:
            return
        ratio, row = self._core.largest_overlap()
        tc = self.contact_time()
        raise InstabilityError(
            f"stopped at step {self.steps} (t = {self.time:.6g} s): particle id "
            f"{int(self.ids[row])} at {np.round(self.positions[row], 6).tolist()} overlaps "
            f"{100 * ratio:.2g} % of a diameter (limit {100 * self._core.overlap_limit:.2g} %): "
            f"the run is going unstable. dt = {self.dt:.3g} s = t_c/{tc / self.dt:.3g} "
            f"(t_c = {tc:.3g} s); {self._unstable_advice(tc)}")

    def _unstable_advice(self, tc: float) -> str:
        """What to change when a run goes unstable at contact time tc."""
        if self.dt > tc / DT_FRACTION_DEFAULT:
            return f"use dt <= t_c/{DT_FRACTION_DEFAULT:g}, or check the stiffness and the forces applied"
        held = (": held gas forces are explicit over the gas step and go unstable where it "
                "nears the particles' drag response time (hold them only far below it)"
                if self.gas_enabled and self.gas_forces_held else "")
        return f"the step resolves the contacts, so check the forces applied{held}"

    def run(self, duration: float, callback: Callable[["Simulation"], object] | None = None,
            every: int = 1000) -> None:
        """Advance by `duration` seconds (rounded to whole steps), calling
        `callback(self)` every `every` steps; a callback returning True stops the run.
        Without gas forces the run also watches its energy (see _check_energy)."""
        self._check_step()
        remaining = int(round(duration / self.dt))
        energy = self._mechanical_energy()
        while remaining > 0:
            chunk = min(every, remaining)
            n_before = self._count()
            self._advance(chunk)
            remaining -= chunk
            energy = self._check_energy(energy, n_before)
            if callback is not None and callback(self) is True:
                break

    #: A DEM-only run may gain no more mechanical energy between two checks than this
    #: fraction of its kinetic plus contact energy (Verlet's own energy error at
    #: t_c/20 is ~0.3 % of the contact energy, and it does not accumulate).
    ENERGY_GROWTH_LIMIT = 0.05

    def _count(self) -> int:
        """Particles in the whole run (all ranks)."""
        return self.n_particles

    def _mechanical_energy(self) -> tuple[float, float] | None:
        """(kinetic + potential + spring energy, kinetic + spring energy), or None where
        energy may come in from outside (gas forces)."""
        if self.gas_enabled or self.n_particles == 0:
            return None
        ke, ec = self.kinetic_energy(), self.contact_energy()
        return ke + self.potential_energy() + ec, ke + ec

    def _check_energy(self, before, n_before: int):
        """Kinetic-energy growth monitor: walls are fixed and contacts dissipate, so a
        rise of the total mechanical energy means the integration is unstable."""
        now = self._mechanical_energy()
        if before is None or now is None or self._count() != n_before:
            return now
        gain = now[0] - before[0]
        if gain > self.ENERGY_GROWTH_LIMIT * max(before[1], now[1]) + 1e-300:
            tc = self.contact_time()
            raise InstabilityError(
                f"stopped at step {self.steps} (t = {self.time:.6g} s): the mechanical "
                f"energy rose by {gain:.3g} J ({100 * gain / max(before[1], now[1]):.0f} % of the "
                f"kinetic and spring energy) with fixed walls and dissipating contacts: "
                f"the run is going unstable. dt = {self.dt:.3g} s = t_c/{tc / self.dt:.3g}; "
                f"use dt <= t_c/{DT_FRACTION_DEFAULT:g}")
        return now

    # -- state ------------------------------------------------------------------------------
    def invalidate_list(self) -> None:
        """Rebuild the neighbour list before the next step, keeping the forces (a
        checkpoint does this so that a restart builds its list at the same step)."""
        self._core.invalidate_list()

    def set_clock(self, time: float, steps: int) -> None:
        """Time and step count (of a restarted run)."""
        self._core.set_clock(float(time), int(steps))
        self._restart_sort_clock()

    @property
    def overlap_limit(self) -> float:
        return self._core.overlap_limit

    @property
    def rotation(self) -> bool:
        """Whether the particles spin (friction on and rotation not switched off)."""
        return self._core.rotation

    @property
    def dt(self) -> float:
        return self._core.dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._core.dt = float(value)
        self._dt_auto = False
        self._checked_n = -1

    @property
    def skin(self) -> float:
        return self._core.skin

    @property
    def time(self) -> float:
        return self._core.time

    @property
    def steps(self) -> int:
        return self._core.steps

    @property
    def n_particles(self) -> int:
        """Particles this simulation integrates (in a parallel run: this rank's own;
        the ghost copies of its neighbours' particles are not in any array here)."""
        return self._core.particles.n_owned

    @property
    def positions(self) -> np.ndarray:
        return self._core.particles.x[:self.n_particles]

    @property
    def velocities(self) -> np.ndarray:
        return self._core.particles.v[:self.n_particles]

    @property
    def angular_velocities(self) -> np.ndarray:
        return self._core.particles.omega[:self.n_particles]

    @property
    def forces(self) -> np.ndarray:
        return self._core.particles.force[:self.n_particles]

    @property
    def torques(self) -> np.ndarray:
        return self._core.particles.torque[:self.n_particles]

    @property
    def radii(self) -> np.ndarray:
        return self._core.particles.radius[:self.n_particles]

    @property
    def densities(self) -> np.ndarray:
        return self._core.particles.density[:self.n_particles]

    @property
    def masses(self) -> np.ndarray:
        return self._core.particles.mass[:self.n_particles]

    @property
    def ids(self) -> np.ndarray:
        return self._core.particles.id[:self.n_particles]

    @property
    def materials(self) -> np.ndarray:
        """Each particle's row in contact_model.materials."""
        return self._core.particles.material[:self.n_particles]

    @property
    def history_width(self) -> int:
        """History values per contact of the law (3 per spring: tangential, rolling)."""
        return self._core.history_width

    @property
    def neighbor_list_builds(self) -> int:
        return self._core.list_builds

    @property
    def n_contacts(self) -> int:
        """Pair and wall contacts carrying a normal force at the last force evaluation."""
        return self._core.n_contacts

    @property
    def history_size(self) -> int:
        """Contact histories stored (pairs in the list plus wall slots); 0 when mu = 0."""
        return self._core.history_size

    @property
    def memory_bytes(self) -> int:
        """Heap bytes the core holds for this scene (arrays, lists, histories)."""
        return self._core.memory_bytes

    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy [J]."""
        m, r = self.masses, self.radii
        trans = 0.5 * np.dot(m, np.einsum("ij,ij->i", self.velocities, self.velocities))
        w = self.angular_velocities
        rot = 0.5 * np.dot(0.4 * m * r * r, np.einsum("ij,ij->i", w, w))
        return float(trans + rot)

    def potential_energy(self) -> float:
        """Gravitational energy -m g.x [J] (zero at the origin)."""
        return float(-np.dot(self.masses, self.positions @ self._core.gravity))

    def contact_energy(self) -> float:
        """Elastic energy in the contact springs [J]."""
        self.update_forces()  # needs the current neighbour list and wall bins
        return self._core.contact_energy()

    def update_forces(self) -> None:
        """Forces and torques at the current state where an edit (particles added or
        removed) left them stale, as the next step would compute them before moving
        (collective in a DistributedSimulation: its _check_step hands particles over)."""
        self._check_step()
        self._core.ensure_forces()
