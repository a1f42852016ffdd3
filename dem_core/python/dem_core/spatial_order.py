"""Rows in a spatial order: particles near in space near in memory.

The pair loop reads each partner's row. In a bed whose rows follow no spatial order
(a random packing, a bed mixed by bubbles) those reads miss the cache. Sorting the
rows at intervals in row-major order of cells one diameter wide (cell_order) brings
most of a lattice order's speed back; what it buys at each bed size is measured in
benchmarks/spatial_sort.py (summarised in benchmarks/README.md).

A sort changes rows, never particles: positions, velocities, spins, forces, held gas
state and contact springs move with their particles (springs by ids), so a sorted run
is the unsorted run with its sums taken in another order (round-off). `ids` name the
particles across sorts; `rows_of(ids)` finds them.
"""

from __future__ import annotations

import weakref
from typing import Callable

import numpy as np

#: Scenes sort beds of at least this many particles (smaller beds fit the caches).
SORT_ABOVE = 20_000
#: ... every this many DEM steps: a sort costs about a step's time plus a list build,
#: and particles scramble their order over many thousands of steps.
SORT_EVERY_DEFAULT = 10_000


def sort_interval(n_particles: int) -> int:
    """The DEM steps between sorts a scene uses for a bed of n particles (0: never)."""
    return SORT_EVERY_DEFAULT if n_particles >= SORT_ABOVE else 0


def cell_order(x: np.ndarray, cell: float) -> np.ndarray:
    """The permutation that puts points x (n, 3) in row-major order of the cubes of
    side `cell` that hold them, slowest along the points' longest extent and fastest
    along their shortest (ties in input order). Each particle's partners then lie in a
    few runs of rows that the pair loop reads forwards (which the hardware prefetches),
    spanning the fewest rows."""
    if len(x) == 0:
        return np.zeros(0, dtype=np.int64)
    if not cell > 0.0:
        raise ValueError(f"cell_order: cell must be > 0, got {cell}")
    lo = x.min(axis=0)
    q = np.floor((x - lo) / cell).astype(np.int64)
    fastest_first = np.argsort(x.max(axis=0) - lo, kind="stable")
    return np.lexsort(tuple(q[:, axis] for axis in fastest_first))


class SpatialSorting:
    """The sorting part of dem_core.Simulation (which provides _core, positions, radii,
    skin, ids, steps)."""

    _sort_every = 0
    _sort_epoch = 0

    @property
    def sort_every(self) -> int:
        """Sort the rows spatially every this many DEM steps, at step counts that are
        multiples of it, so a restarted run sorts where the original did (0: never,
        the default: rows then keep insertion order)."""
        return self._sort_every

    @sort_every.setter
    def sort_every(self, steps: int) -> None:
        if int(steps) != steps or steps < 0:
            raise ValueError(f"sort_every must be a whole number of DEM steps >= 0 (0: "
                             f"never), got {steps!r}")
        self._sort_every = int(steps)
        self._restart_sort_clock()

    def _restart_sort_clock(self) -> None:
        """The last due sort is the one at the current step count (a new setting, a
        restart)."""
        self._sort_epoch = self.steps // self._sort_every if self._sort_every else 0

    def on_reorder(self, callback: Callable[[np.ndarray], None]) -> None:
        """Call callback(order) after every sort (new row k was row order[k]), for
        whoever keeps per-row data; a bound method is held weakly."""
        ref = weakref.WeakMethod(callback) if hasattr(callback, "__self__") else (lambda: callback)
        self.__dict__.setdefault("_reorder_listeners", []).append(ref)

    def rows_of(self, ids) -> np.ndarray:
        """The current rows of the particles with these ids (ValueError for an id that
        is not here)."""
        ids = np.asarray(ids, dtype=np.int64)
        by_id = np.argsort(self.ids, kind="stable")
        sorted_ids = self.ids[by_id]
        at = np.minimum(np.searchsorted(sorted_ids, ids), max(len(sorted_ids) - 1, 0))
        missing = ids if not len(sorted_ids) else ids[sorted_ids[at] != ids]
        if len(missing):
            raise ValueError(f"no particle with id {int(missing[0])} here")
        return by_id[at]

    def sort_spatially(self) -> np.ndarray:
        """Put the rows in row-major order of cells one largest diameter wide
        (cell_order); returns the order (new row k was row order[k])."""
        cell = 2.0 * float(self.radii.max(initial=0.0))
        order = cell_order(self.positions, cell if cell > 0 else 1.0)
        self._core.reorder(order)
        self._after_reorder(order)
        listeners = self.__dict__.get("_reorder_listeners", [])
        for ref in list(listeners):
            callback = ref()
            if callback is None:
                listeners.remove(ref)
            else:
                callback(order)
        return order

    def _after_reorder(self, order: np.ndarray) -> None:
        """Per-row state of the simulation itself (a decomposed run's)."""

    def _sort_due(self) -> bool:
        """A multiple of sort_every was passed since the last sort."""
        if not self._sort_every or self.steps // self._sort_every <= self._sort_epoch:
            return False
        self._sort_epoch = self.steps // self._sort_every
        return True

    def _steps_to_sort(self, n: int) -> int:
        """How many of the next n steps to take before the next due sort."""
        if not self._sort_every:
            return n
        return min(n, self._sort_every - self.steps % self._sort_every)
