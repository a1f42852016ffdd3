"""Which gas cell holds each particle, tracked from one coupling step to the next.

The first location uses dolfinx's bounding-box tree; afterwards the C++ tracker tests
each particle's last cell, then that cell's vertex neighbours, then walks: a particle
moves far less than a cell per coupling step, so this is one containment test for
most particles (dolfinx's generic search costs ~13 us per point here).
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np
from dolfinx import geometry

from dem_core import _core
from fem_gas.mesh_io import GasMesh


class ParticleLocator:
    """Cells of points in one rank's part of a gas mesh (owned and ghost cells, in
    dolfinx's local cell numbering); -1 for a point outside it."""

    def __init__(self, gas_mesh: GasMesh) -> None:
        mesh = gas_mesh.mesh
        if mesh.geometry.cmaps[0].degree != 1:
            raise ValueError("ParticleLocator needs a mesh of linear cells (geometry degree 1)")
        self.mesh = mesh
        dofmap = np.asarray(mesh.geometry.dofmaps[0], dtype=np.int64)
        if dofmap.shape[1] not in (4, 8):
            raise ValueError(f"ParticleLocator supports tetrahedra and hexahedra, got cells "
                             f"with {dofmap.shape[1]} nodes")
        self._core = _core.CellLocator(mesh.geometry.x, dofmap)
        self._tree = None

    @property
    def n_cells(self) -> int:
        return self._core.n_cells

    @property
    def n_vertices(self) -> int:
        return self._core.n_vertices

    def initial_cells(self, x: np.ndarray) -> np.ndarray:
        """Cells of points x (n, 3) from scratch: dolfinx's tree search (which also
        accepts points a little outside a cell), confirmed by the tracker's exact
        test, so that every later track() agrees (-1: in none of this rank's cells)."""
        tdim = self.mesh.topology.dim
        if self._tree is None:
            n = self.mesh.topology.index_map(tdim).size_local + \
                self.mesh.topology.index_map(tdim).num_ghosts
            self._tree = geometry.bb_tree(self.mesh, tdim, entities=np.arange(n, dtype=np.int32))
        pts = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, 3)
        candidates = geometry.compute_collisions_points(self._tree, pts)
        colliding = geometry.compute_colliding_cells(self.mesh, candidates, pts)
        cells = np.full(len(pts), -1, dtype=np.int64)
        off = colliding.offsets
        found = np.flatnonzero(off[1:] > off[:-1])
        cells[found] = colliding.array[off[:-1][found]]
        confirmed = cells[found]
        self._core.track(pts[found].T, confirmed)  # the guess, then its neighbours
        cells[found] = confirmed
        return cells

    def track(self, x: np.ndarray, cells: np.ndarray) -> int:
        """Update `cells` (int64, one per point, the last known cells) in place for the
        points' new positions x (n, 3); returns how many needed a walk."""
        if cells.dtype != np.int64 or cells.shape != (len(x),):
            raise ValueError(f"cells must be an int64 array of shape ({len(x)},)")
        xt = np.asarray(x, dtype=np.float64)
        return self._core.track(xt.T, cells)
