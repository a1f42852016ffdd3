"""The gas mesh's partition as the DEM's domain decomposition (DESIGN.md).

A rank owns the particles whose centres lie in its cells (dolfinx partitions without
ghost cells here, so a rank's cells are its owned cells). A particle in a cell that
shares a vertex with cells of rank r is sent to r as a ghost. That is enough for every
pair within the contact cut-off when no cell is thinner than the cut-off: two cells
that share no vertex are then at least one cell width apart. DistributedSimulation
(dem_core.parallel) uses this object through four things: `comm`, `locator`,
`halo` and `owners()`; it knows nothing else about the mesh.
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np
from dolfinx import geometry
from mpi4py import MPI

from coupling.locate import ParticleLocator
from fem_gas.mesh_io import GasMesh

#: Bounding-box padding of the global owner search [m]: a point on a face between
#: two ranks' cells must be found by at least one of them.
OWNER_SEARCH_PADDING = 1e-9


def _vertex_sharers(mesh) -> list[set[int]]:
    """For each local vertex, the other ranks whose cells hold it."""
    comm, me = mesh.comm, mesh.comm.rank
    vmap = mesh.topology.index_map(0)
    n_local = vmap.size_local + vmap.num_ghosts
    sharers: list[set[int]] = [set() for _ in range(n_local)]
    dest = vmap.index_to_dest_ranks(1921)  # (the argument is an MPI tag)
    outbox: list[list] = [[] for _ in range(comm.size)]
    first = vmap.local_range[0]
    for v in range(vmap.size_local):
        ranks = [int(r) for r in dest.links(v)]
        if not ranks:
            continue
        sharers[v].update(ranks)
        for r in ranks:  # every sharer learns all the others (3+ ranks at a vertex)
            outbox[r].append((first + v, ranks + [me]))
    inbox = comm.alltoall(outbox)
    ghost_local = {int(g): vmap.size_local + k for k, g in enumerate(vmap.ghosts)}
    for messages in inbox:
        for global_v, ranks in messages:
            sharers[ghost_local[global_v]].update(r for r in ranks if r != me)
    return sharers


def cell_widths(mesh) -> np.ndarray:
    """Smallest distance between two disjoint faces/edges/vertices of each owned cell,
    the cell's thinnest point [m]: hexahedra (boxes) their shortest edge; tetrahedra
    the least of their four heights and three opposite-edge distances."""
    n = mesh.topology.index_map(mesh.topology.dim).size_local
    nodes = mesh.geometry.x[np.asarray(mesh.geometry.dofmaps[0])[:n]]
    if nodes.shape[1] == 8:  # dolfinx hexahedron: vertex bits (x, y, z) = (1, 2, 4)
        edges = [(a, a | b) for a in range(8) for b in (1, 2, 4) if not a & b]
        return np.min([np.linalg.norm(nodes[:, j] - nodes[:, i], axis=1) for i, j in edges],
                      axis=0)
    widths = []
    for apex in range(4):  # height over the opposite face
        a, b, c = (k for k in range(4) if k != apex)
        normal = np.cross(nodes[:, b] - nodes[:, a], nodes[:, c] - nodes[:, a])
        height = np.abs(np.einsum("ij,ij->i", normal, nodes[:, apex] - nodes[:, a]))
        widths.append(height / np.linalg.norm(normal, axis=1))
    for (a, b), (c, d) in (((0, 1), (2, 3)), ((0, 2), (1, 3)), ((0, 3), (1, 2))):
        cross = np.cross(nodes[:, b] - nodes[:, a], nodes[:, d] - nodes[:, c])
        gap = np.abs(np.einsum("ij,ij->i", cross, nodes[:, c] - nodes[:, a]))
        widths.append(gap / np.linalg.norm(cross, axis=1))
    return np.min(widths, axis=0)


class MeshPartition:
    """One rank's share of a gas mesh, seen as the DEM's subdomain.

    halo: {rank r: bool mask over this rank's cells, True for a cell sharing a vertex
        with a cell of r} (the cells whose particles r sees as ghosts).
    """

    def __init__(self, gas_mesh: GasMesh) -> None:
        mesh = gas_mesh.mesh
        self.comm: MPI.Comm = mesh.comm
        self.mesh = mesh
        tdim = mesh.topology.dim
        cmap = mesh.topology.index_map(tdim)
        if cmap.num_ghosts:
            raise ValueError("the DEM decomposition needs a mesh partitioned without ghost "
                             "cells (dolfinx GhostMode.none)")
        self.n_cells = cmap.size_local
        self.locator = ParticleLocator(gas_mesh)
        mesh.topology.create_connectivity(tdim, 0)
        c2v = mesh.topology.connectivity(tdim, 0)
        sharers = _vertex_sharers(mesh)
        self.halo: dict[int, np.ndarray] = {}
        for c in range(self.n_cells):
            for r in set().union(*(sharers[v] for v in c2v.links(c))):
                self.halo.setdefault(r, np.zeros(self.n_cells, dtype=bool))[c] = True
        self.halo = dict(sorted(self.halo.items()))
        local = float(cell_widths(mesh).min(initial=np.inf))
        self.smallest_width = self.comm.allreduce(local, op=MPI.MIN)

    def owners(self, x: np.ndarray) -> np.ndarray:
        """Rank owning the cell of each point x (n, 3) of this rank (-1: outside the
        mesh). Collective: every rank calls it, with its own (possibly no) points."""
        pts = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, 3)
        data = geometry.determine_point_ownership(self.mesh, pts, OWNER_SEARCH_PADDING)
        return np.asarray(data.src_owner, dtype=np.int64)

    def check_cut_off(self, cutoff: float) -> None:
        """Refuse cells thinner than the contact cut-off (largest diameter + skin)."""
        if self.smallest_width < cutoff:
            raise ValueError(
                f"the thinnest gas cell is {self.smallest_width * 1e3:.3g} mm across, below "
                f"the contact cut-off {cutoff * 1e3:.3g} mm (largest diameter + skin): the "
                f"parallel DEM's one-cell ghost layer would miss contacts. Coarsen the mesh "
                f"there (cells >= the cut-off) or run on one rank")
