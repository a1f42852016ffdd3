"""The DEM on several MPI ranks: one subdomain per rank, ghosts, migration.

The decomposition is a partition object (coupling.partition.MeshPartition for a gas
mesh) giving the communicator, a cell locator, ghost candidates and a global owner
search. A rank integrates the particles in its cells; those within reach (largest
diameter + skin) of one of rank r's particles are sent to r as ghosts (read-only
copies that only enter its contact forces), found among the candidates the partition
names near the two ranks' common surface.
An owned-ghost pair is computed by both ranks, each keeping its own particle's half:
both evaluate the same pair from the same numbers, so no force is communicated.

Each step, in two halves around the exchange (DemSystem.begin_step/finish_step):
  kick + drift -> one Allreduce: did any particle leave its skin (or a step fail)?
  no:  ghosts' positions, velocities and spins refreshed from their owners;
  yes: the ghosts refreshed and every rank rebuilds its list; or, once a particle
       moved more than half the hand-over skin (HANDOVER_SKINS skins) since the last
       redistribution: redistribute: particles now in another rank's cell migrate
       there with their forces, gas state and contact springs (keyed by ids), ghosts
       are re-chosen (out to reach = largest diameter + skin + hand-over skin);
  -> forces -> kick.
A rebuild is thus a global decision, and at every rebuild the ghosts hold each
particle that can come within the list's reach, as the Verlet skin requires. Every
redistribution also checks that the global particle count and mass equal what was
added minus what was removed.
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

from dem_core import _core
from dem_core.contact_history import ContactHistory
from dem_core.simulation import InstabilityError, Simulation

_COLUMNS = _core.BLOCK_COLUMNS  # the hand-over blocks' layout (dem_core/handover.hpp)
_MOTION, _GHOST, _X = _COLUMNS["motion_cols"], _COLUMNS["ghost_cols"], _COLUMNS["x"]
_HANDOVER_STALE = _core.DemSystem.HANDOVER_STALE
#: Ghosts reach this many skins beyond the neighbour list, so that the ranks
#: redistribute only every few list rebuilds (each rebuild between them is local).
HANDOVER_SKINS = 3.0


class ParticlesLostError(RuntimeError):
    """The ranks together hold fewer or more particles (or mass) than were added."""


class DistributedSimulation(Simulation):
    """A Simulation whose particles are spread over the ranks of `partition.comm`.

    The arrays (positions, ids, ...) hold this rank's own particles; `cells` their
    cells in the partition's mesh (local numbering, -1 outside it), valid after
    `redistribute()`. Calls that change the particle set are collective: every rank
    calls add_particles/remove_particles (with its own, possibly no, particles) and
    step/run with the same arguments. On one rank it is a plain Simulation.
    """

    def __init__(self, partition, contact=None, gravity=(0.0, -9.81, 0.0), dt=None,
                 skin=None, overlap_limit=None, rotation=True) -> None:
        kwargs = {} if overlap_limit is None else {"overlap_limit": overlap_limit}
        super().__init__(contact, gravity, dt, skin, rotation=rotation, **kwargs)
        self.partition = partition
        self.comm: MPI.Comm = partition.comm
        self.cells = np.zeros(0, dtype=np.int64)
        self._sends: dict[int, np.ndarray] = {}  # rank -> rows it holds as ghosts
        self._ghost_slices: dict[int, slice] = {}  # rank -> its ghosts' rows here
        self._ghost_motion = np.zeros((0, _MOTION))
        self._dirty = True  # redistribute before the next step
        self._needs_check = True  # dt, skin and the placement, when particles were added
        self._ledger = np.zeros(2)  # particles and mass added minus removed, this rank
        self._next_id = 0
        self._given_history: list[ContactHistory] = []  # set_contact_history, until placed
        self._ghost_reach = 0.0  # largest diameter + skin, set with dt and skin
        self.migrated = 0  # particles this rank handed to others, all runs
        self.timing = {"halo_s": 0.0, "redistribute_s": 0.0}

    # -- the particle set (collective) --------------------------------------------
    def add_particles(self, positions, radius, density=None, velocities=None, ids=None,
                      material=None, replicated: bool = False) -> np.ndarray:
        """Add particles (collective). Each rank passes its own new particles, which
        move to the ranks owning their cells at the next step; or, with
        `replicated=True`, every rank passes the same arrays and keeps the ones in
        its cells. New ids are globally unique. Returns the ids added on this rank."""
        x = np.atleast_2d(np.asarray(positions, dtype=float)).reshape(-1, 3)
        n = len(x)
        r = np.broadcast_to(np.asarray(radius, dtype=float), (n,))
        mat = self._material_indices(material, n)
        rho = np.broadcast_to(np.asarray(self._densities_of(mat) if density is None else density,
                                         dtype=float), (n,))
        v = np.zeros_like(x) if velocities is None else np.asarray(velocities, dtype=float)
        mine = np.ones(n, dtype=bool)
        cells = np.full(n, -1, dtype=np.int64)
        if replicated:
            mine, cells = self.owned(x)
        if ids is None:
            first = self._next_id + (0 if replicated else self.comm.exscan(n) or 0)
            ids = first + np.arange(n, dtype=np.int64)
        ids = np.asarray(ids, dtype=np.int64).reshape(-1)
        if len(ids) != n:
            raise ValueError(f"ids must have one entry per particle ({n}), got {len(ids)}")
        self._next_id = self.comm.allreduce(int(ids.max(initial=self._next_id - 1)) + 1,
                                            op=MPI.MAX)
        self._drop_ghosts()
        added = super().add_particles(x[mine], r[mine], rho[mine], v[mine], ids=ids[mine],
                                      material=mat[mine])
        self.cells = np.concatenate([self.cells, cells[mine]])
        self._ledger += (len(added), float(self.masses[-len(added):].sum()) if len(added) else 0.0)
        self._dirty = self._needs_check = True
        return added

    def owned(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(mask of the positions x, the same on every rank, that lie in this rank's
        cells, their cells here): a centre on a face two ranks share goes to the lower
        rank. A centre in no rank's cell raises ValueError (collective)."""
        cells = self.partition.locator.initial_cells(x)
        claim = np.where(cells >= 0, self.comm.rank, self.comm.size).astype(np.int64)
        self.comm.Allreduce(MPI.IN_PLACE, claim, op=MPI.MIN)
        outside = np.flatnonzero(claim == self.comm.size)
        if len(outside):
            raise ValueError(f"{len(outside)} particles lie outside the mesh, e.g. at "
                             f"{np.round(x[outside[0]], 6).tolist()}: every centre must "
                             f"lie in a cell of the decomposition's mesh")
        mine = claim == self.comm.rank
        return mine, cells

    def remove_particles(self, rows) -> int:
        """Remove own particles by row or mask (not collective; the ghosts they left
        on other ranks go at the next redistribution, which the caller must trigger
        on every rank, e.g. by redistribute())."""
        rows = np.asarray(rows)
        gone = np.flatnonzero(rows) if rows.dtype == bool else rows.astype(np.int64)
        self._ledger -= (len(gone), float(self.masses[gone].sum()))
        self.cells = np.delete(self.cells, gone)
        removed = super().remove_particles(gone)
        self._dirty = True
        return removed

    def gather(self, *names: str) -> list[np.ndarray]:
        """Arrays of all ranks' particles, ordered by id, on every rank (collective;
        for output and checks, not for every step). names: 'ids', 'positions', ..."""
        ids = np.concatenate(self.comm.allgather(self.ids))
        order = np.argsort(ids, kind="stable")
        return [np.concatenate(self.comm.allgather(np.asarray(getattr(self, n))))[order]
                for n in names]

    def set_contact_history(self, history: ContactHistory) -> None:
        """Springs by ids, as in Simulation; on several ranks `history` may hold the
        springs of the whole run (e.g. a settled bed's): each rank takes those of its
        particles and their ghosts at the next redistribution."""
        if self.comm.size == 1:
            super().set_contact_history(history)
        else:
            self._given_history.append(history)
            self._dirty = True

    def contact_history(self) -> ContactHistory:
        """As Simulation's, with the springs that set_contact_history gave and no
        redistribution has handed out yet: those of this rank's particles (a pair's
        under its first id), so that a bed captured before its first step keeps them."""
        current = super().contact_history()
        if not self._given_history:
            return current
        parts = [current]
        for h in self._given_history:
            pairs, walls = np.isin(h.pair_ids[:, 0], self.ids), np.isin(h.wall_ids, self.ids)
            parts.append(ContactHistory(h.pair_ids[pairs], h.pair_springs[pairs],
                                        h.wall_ids[walls], h.wall_keys[walls],
                                        h.wall_springs[walls], h.wall_normals[walls]))
        return ContactHistory(**{f: np.concatenate([getattr(h, f) for h in parts])
                                 for f in ContactHistory.__dataclass_fields__})

    def global_count(self) -> int:
        """Particles on all ranks (collective)."""
        return self.comm.allreduce(self.n_particles, op=MPI.SUM)

    # -- stepping ----------------------------------------------------------------------------
    def _advance(self, n: int) -> None:
        if self.comm.size == 1:
            super()._advance(n)
            return
        core = self._core
        if self.comm.allreduce(self._dirty, op=MPI.MAX):
            self._redistribute()
        core.ensure_forces()
        flags = np.zeros(2, dtype=np.int64)  # (left a skin, a step failed) on any rank
        trouble = 0
        for _ in range(n):
            flags[:] = (core.begin_step(), trouble)
            self.comm.Allreduce(MPI.IN_PLACE, flags, op=MPI.MAX)
            if flags[1]:
                break
            if flags[0] == _HANDOVER_STALE:
                self._redistribute()
            else:
                self._refresh_ghosts()
            try:
                trouble = int(core.finish_step(bool(flags[0])))
            except _core.UnstableError:
                trouble = 2
        if self.comm.allreduce(trouble or int(flags[1]), op=MPI.MAX):
            self._raise_instability()
        self._check_stable()

    def _raise_instability(self) -> None:
        ratio, row = self._core.largest_overlap()
        raise InstabilityError(
            f"stopped at step {self.steps} (t = {self.time:.6g} s): a rank's step exceeded "
            f"the overlap limit or went non-finite (largest overlap here {100 * ratio:.0f} % "
            f"of a diameter); use dt <= t_c/20 and check the forces applied")

    def _refresh_ghosts(self) -> None:
        t0 = MPI.Wtime()
        requests = [self.comm.Irecv(self._ghost_motion[rows], source=r, tag=7)
                    for r, rows in self._ghost_slices.items()]
        packed = [self._core.pack(rows, _MOTION) for rows in self._sends.values()]
        requests += [self.comm.Isend(buf, dest=r, tag=7) for r, buf in zip(self._sends, packed)]
        MPI.Request.Waitall(requests)
        self._core.set_ghost_motion(self._ghost_motion)
        self.timing["halo_s"] += MPI.Wtime() - t0

    # -- checks, made collective: a check failing on one rank stops every rank ----------
    def _collective(self, check, *args) -> None:
        error = None
        try:
            check(*args)
        except ValueError as e:
            error = str(e)
        errors = [e for e in self.comm.allgather(error) if e]
        if errors:
            raise ValueError(errors[0])

    def _lightest(self) -> tuple[np.ndarray, np.ndarray]:
        """Per material, the smallest particle mass and radius on any rank (collective)."""
        masses, radii = super()._lightest()
        self.comm.Allreduce(MPI.IN_PLACE, masses, op=MPI.MIN)
        self.comm.Allreduce(MPI.IN_PLACE, radii, op=MPI.MIN)
        return masses, radii

    def _check_step(self, initial_overlaps: bool = True) -> None:
        if self.comm.size == 1:
            super()._check_step(initial_overlaps)
            return
        checking = self._set_reach()
        if self.comm.allreduce(self._dirty, op=MPI.MAX):
            self._redistribute()
        if checking:
            self._collective(self._check_placement, initial_overlaps)

    def _set_reach(self) -> bool:
        """After particles were added: dt, skin and the ghosts' reach (largest
        diameter + skin) over all ranks, and the cut-off check. Collective; True if
        it ran."""
        if not (self._needs_check and self._count() > 0):
            return False
        self._needs_check = False
        r_max = self.comm.allreduce(float(self.radii.max(initial=0.0)), op=MPI.MAX)
        self._set_dt_and_skin(self.contact_time(), r_max)
        self._core.set_handover_skin(HANDOVER_SKINS * self.skin)
        self._ghost_reach = 2.0 * r_max + (1.0 + HANDOVER_SKINS) * self.skin
        self._collective(self.partition.check_reach, self._ghost_reach)
        return True

    def _check_stable(self) -> None:
        bad = ~(np.isfinite(self.positions).all(axis=1) & np.isfinite(self.velocities).all(axis=1))
        counts = self.comm.allgather(int(bad.sum()))
        if any(counts):
            raise InstabilityError(
                f"at step {self.steps} (t = {self.time:.6g} s) particles have NaN or inf "
                f"positions or velocities (per rank: {counts}): a force that was NaN or a "
                f"time step beyond the stability limit")

    def _count(self) -> int:
        return self.global_count()

    def _mechanical_energy(self) -> tuple[float, float] | None:
        if self.gas_enabled:
            return None
        # (contact_energy is collective: every rank calls it, with particles or none)
        local = np.array([self.kinetic_energy(), self.potential_energy(),
                          self.contact_energy()])
        self.comm.Allreduce(MPI.IN_PLACE, local, op=MPI.SUM)
        ke, pe, ec = local
        return (ke + pe + ec, ke + ec) if self._count() else None

    # -- redistribution -----------------------------------------------------------------------
    def redistribute(self) -> None:
        """Hand particles to the ranks owning their cells and re-choose the ghosts
        (collective; between steps). Afterwards every particle of this rank is in one
        of its cells (or outside the mesh) and `cells` says which."""
        if self.comm.size == 1:
            self._locate()
            self._dirty = False
            return
        self._set_reach()
        self._redistribute()

    def _locate(self) -> np.ndarray:
        """Track each own particle's cell; True where it is not in one of ours."""
        x, cells, loc = self.positions, self.cells, self.partition.locator
        new = cells < 0
        if new.any():
            cells[new] = loc.initial_cells(x[new])
        if (~new).any():
            tracked = cells[~new].copy()
            loc.track(x[~new], tracked)
            cells[~new] = tracked
        return cells < 0

    def _redistribute(self) -> None:
        t0 = MPI.Wtime()
        comm, core, me = self.comm, self._core, self.comm.rank
        away = self._locate()
        dest = np.full(self.n_particles, me, dtype=np.int64)
        if comm.allreduce(int(away.sum()), op=MPI.SUM):
            owners = self.partition.owners(self.positions[away])
            dest[away] = np.where(owners >= 0, owners, me)  # outside the mesh: stays
            # the walk can leave our cells on its way to one of ours (a non-convex part)
            ours = np.flatnonzero(away)[owners == me]
            self.cells[ours] = self.partition.locator.initial_cells(self.positions[ours])
        migrant_cols = self._migrant_cols
        outbox = [None] * comm.size
        for r in np.unique(dest[dest != me]):
            rows = np.flatnonzero(dest == r)
            outbox[r] = (core.pack(rows, migrant_cols), self.ids[rows].copy(),
                         core.history_of(rows))
        inbox = [m for m in comm.alltoall(outbox) if m is not None]
        keep = dest == me
        arrivals = (np.concatenate([m[0] for m in inbox]) if inbox
                    else np.zeros((0, migrant_cols)))
        arrival_ids = np.concatenate([m[1] for m in inbox]) if inbox else np.zeros(0, np.int64)
        arrival_cells = self.partition.locator.initial_cells(arrivals[:, _X:_X + 3])
        self.migrated += int((~keep).sum())
        # ghosts, chosen from the particles this rank will own
        kept_rows = np.flatnonzero(keep)
        cells = np.concatenate([self.cells[kept_rows], arrival_cells])
        own_ids = np.concatenate([self.ids[kept_rows], arrival_ids])
        positions = np.concatenate([self.positions[kept_rows], arrivals[:, _X:_X + 3]])
        reach = self._ghost_reach
        candidates = self.partition.ghost_candidates(positions, reach)
        theirs = comm.alltoall([positions[candidates[r]] if r in candidates else None
                                for r in range(comm.size)])
        candidates = {r: rows[_core.points_near(positions[rows], theirs[r], reach)]
                      for r, rows in candidates.items() if theirs[r] is not None}
        ghost_out, self._sends = [None] * comm.size, {}
        for r, new_rows in candidates.items():
            from_kept = new_rows[new_rows < len(kept_rows)]
            from_arrivals = new_rows[new_rows >= len(kept_rows)] - len(kept_rows)
            block = np.concatenate([core.pack(kept_rows[from_kept], _GHOST),
                                    arrivals[from_arrivals, :_GHOST]])
            ghost_out[r] = (block, own_ids[new_rows])
            self._sends[r] = new_rows
        ghost_in = comm.alltoall(ghost_out)
        ghosts, ghost_ids, self._ghost_slices, start = [], [], {}, 0
        for r, message in enumerate(ghost_in):
            if message is None:
                continue
            ghosts.append(message[0])
            ghost_ids.append(message[1])
            self._ghost_slices[r] = slice(start, start + len(message[1]))
            start += len(message[1])
        ghost_block = np.concatenate(ghosts) if ghosts else np.zeros((0, _GHOST))
        ghost_ids = np.concatenate(ghost_ids) if ghost_ids else np.zeros(0, np.int64)
        self._ghost_motion = np.ascontiguousarray(ghost_block[:, :_MOTION])
        core.redistribute(keep, np.ascontiguousarray(arrivals), arrival_ids,
                          np.ascontiguousarray(ghost_block), ghost_ids)
        self.cells = cells
        given = [((h.pair_ids, h.pair_springs),
                  (h.wall_ids, h.wall_keys, h.wall_springs, h.wall_normals))
                 for h in self._given_history]
        for pairs, walls in [m[2] for m in inbox] + given:
            core.add_history(*pairs, *walls)
        self._given_history = []
        self._check_ledger(int((~keep).sum()), len(arrival_ids))
        self._dirty = False
        if self._sort_due():  # (every rank's step count is the same)
            self.sort_spatially()
        self.timing["redistribute_s"] += MPI.Wtime() - t0

    def _after_reorder(self, order: np.ndarray) -> None:
        """The cells and the rows sent as ghosts follow the owned rows."""
        self.cells = self.cells[order]
        new_row = np.empty_like(order)
        new_row[order] = np.arange(len(order))
        self._sends = {r: new_row[rows] for r, rows in self._sends.items()}

    @property
    def _migrant_cols(self) -> int:
        """Columns of a migrating particle's block (more with gas forces on)."""
        return _COLUMNS["gas_migrant_cols" if self.gas_enabled else "migrant_cols"]

    def _drop_ghosts(self) -> None:
        """No ghost rows (before own particles are added; they come back at the
        next redistribution), keeping every own particle and its springs."""
        if self._core.particles.n_owned == len(self._core.particles):
            return
        self._core.redistribute(np.ones(self.n_particles, dtype=bool),
                                np.zeros((0, self._migrant_cols)),
                                np.zeros(0, np.int64), np.zeros((0, _GHOST)),
                                np.zeros(0, np.int64))
        self._sends, self._ghost_slices = {}, {}
        self._ghost_motion = np.zeros((0, _MOTION))

    def _check_ledger(self, sent: int, received: int) -> None:
        """Global particle count and mass against the ledger of adds and removals."""
        masses = self.masses
        totals = np.array([self.n_particles, masses.sum(), *self._ledger])
        self.comm.Allreduce(MPI.IN_PLACE, totals, op=MPI.SUM)
        have_n, have_m, want_n, want_m = totals
        if have_n == want_n and abs(have_m - want_m) <= 1e-9 * abs(want_m):
            return
        per_rank = self.comm.allgather((self.n_particles, sent, received))
        detail = "; ".join(f"rank {r}: holds {n}, sent {s}, received {a}"
                           for r, (n, s, a) in enumerate(per_rank))
        raise ParticlesLostError(
            f"step {self.steps}: the ranks hold {int(have_n)} particles of mass "
            f"{have_m:.9g} kg, but {int(want_n)} ({want_m:.9g} kg) were added and not "
            f"removed; at this redistribution {detail}")
