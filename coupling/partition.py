"""The gas mesh's partition as the DEM's domain decomposition (docs/architecture.md).

A rank owns the particles whose centres lie in its cells (dolfinx partitions without
ghost cells here, so a rank's cells are its owned cells). Ghosts are chosen
geometrically, so that thin cells (tetrahedra) cost nothing: a pair of particles on
ranks A and B within the contact reach meets across the surface where A's and B's
cells touch, whose facets have their vertices among the vertices A and B share; every
point of it lies within the longest cell edge of one of them. So the particles of A
within reach + longest edge of those shared vertices are B's ghost candidates, and
DistributedSimulation keeps those within reach of B's own candidates (an exact test).
The premise is that no third rank's cells separate A and B by less than the reach,
which the slab partitions used here (several cells thick) satisfy.
DistributedSimulation (dem_core.parallel) uses this object through `comm`, `locator`,
`ghost_candidates()` and `owners()`; it knows nothing else about the mesh.
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np
from mpi4py import MPI

from coupling.locate import ParticleLocator
from dem_core import _core
from fem_gas.mesh_io import GasMesh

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


class MeshPartition:
    """One rank's share of a gas mesh, seen as the DEM's subdomain.

    interface: {rank r: coordinates (k, 3) of the vertices this rank shares with r}.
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
        sharers = _vertex_sharers(mesh)
        nodes = _vertex_nodes(mesh)
        shared: dict[int, list[int]] = {}
        for v, ranks in enumerate(sharers):
            for r in ranks:
                shared.setdefault(r, []).append(v)
        self.interface = {r: mesh.geometry.x[nodes[vs]] for r, vs in sorted(shared.items())}
        self.longest_edge = _longest_edge(mesh)

    def ghost_candidates(self, x: np.ndarray, reach: float) -> dict[int, np.ndarray]:
        """{rank r: rows of the points x (n, 3) that may lie within `reach` of r's
        cells} (see the module docstring)."""
        return {r: np.flatnonzero(_core.points_near(x, shared, reach + self.longest_edge))
                for r, shared in self.interface.items()}

    def owners(self, x: np.ndarray) -> np.ndarray:
        """Rank owning the cell of each point x (n, 3) of this rank: this rank if one of
        its cells holds it, else the lowest neighbour rank whose cells do (the points
        come from this rank's particles, which move less than a cell between two
        calls), -1 if none. Collective: every rank calls it, with its own (possibly
        no) points. Every rank decides with the same exact containment test as the
        tracker, so the owner found will find the point again."""
        pts = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, 3)
        owner = np.where(self.locator.initial_cells(pts) >= 0, self.comm.rank, -1)
        asked = self.comm.alltoall([pts[owner < 0] if r in self.interface else None
                                    for r in range(self.comm.size)])
        found = self.comm.alltoall([None if p is None else self.locator.initial_cells(p) >= 0
                                    for p in asked])
        away = np.flatnonzero(owner < 0)
        for r in sorted(self.interface, reverse=True):  # the lowest rank last: it wins
            owner[away[found[r]]] = r
        return owner

    def check_reach(self, reach: float) -> None:
        """The ghosts' premise (module docstring): where this rank lies between two ranks
        that share no vertex, its interfaces with them are at least `reach` apart, so
        that no contact passes over it unseen. Collective."""
        neighbours = self.comm.allgather(sorted(self.interface))
        ranks = sorted(self.interface)
        for k, a in enumerate(ranks):
            for b in ranks[k + 1:]:
                if b not in neighbours[a] and \
                        _core.points_near(self.interface[a], self.interface[b], reach).any():
                    raise ValueError(
                        f"rank {self.comm.rank}'s part of the gas mesh is thinner than the "
                        f"contact reach {reach * 1e3:.3g} mm between ranks {a} and {b}: run on "
                        f"fewer ranks, or with a coarser decomposition of this mesh")


def _vertex_nodes(mesh) -> np.ndarray:
    """Geometry node of each local vertex (linear cells: cell vertices are nodes)."""
    tdim = mesh.topology.dim
    mesh.topology.create_connectivity(tdim, 0)
    c2v = np.asarray(mesh.topology.connectivity(tdim, 0).array).reshape(len(
        mesh.geometry.dofmaps[0]), -1)
    nodes = np.empty(mesh.topology.index_map(0).size_local + mesh.topology.index_map(0).num_ghosts,
                     dtype=np.int64)
    nodes[c2v.ravel()] = np.asarray(mesh.geometry.dofmaps[0]).ravel()
    return nodes


def _longest_edge(mesh) -> float:
    """Longest cell edge of this rank's cells [m] (an upper bound of facet sizes)."""
    x = mesh.geometry.x[np.asarray(mesh.geometry.dofmaps[0])]
    if len(x) == 0:
        return 0.0
    k = x.shape[1]
    return float(max(np.linalg.norm(x[:, i] - x[:, j], axis=1).max()
                     for i in range(k) for j in range(i + 1, k)))
