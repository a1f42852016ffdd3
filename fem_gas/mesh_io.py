"""Meshes for the gas: from a gmsh model or a .msh file, with boundary names."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx/petsc4py)
import gmsh
from dolfinx.io import gmsh as dolfinx_gmsh
import numpy as np
from dolfinx import fem, graph
from dolfinx.cpp.mesh import cell_num_vertices
from dolfinx.mesh import Mesh, MeshTags, entities_to_geometry
from mpi4py import MPI

from meshes.tagging import gmsh_session  # noqa: F401  (fem_gas.mesh_io.gmsh_session)


@dataclass
class GasMesh:
    """A dolfinx mesh with its facet tags and the names of its boundary groups."""

    mesh: Mesh
    facet_tags: MeshTags
    boundaries: dict[str, int]  # physical name -> facet tag

    def smallest_edge(self) -> float:
        """Length of the shortest cell edge over all ranks [m]."""
        mesh = self.mesh
        mesh.topology.create_entities(1)
        mesh.topology.create_connectivity(1, mesh.topology.dim)
        n = mesh.topology.index_map(1).size_local
        nodes = entities_to_geometry(mesh, 1, np.arange(n, dtype=np.int32))
        x = mesh.geometry.x
        local = np.linalg.norm(x[nodes[:, 0]] - x[nodes[:, 1]], axis=1).min(initial=np.inf)
        return float(mesh.comm.allreduce(local, op=MPI.MIN))

    def cell_diameter(self) -> fem.Function:
        """Each cell's largest distance between two of its vertices, as a DG0 field:
        UFL's CellDiameter for straight cells, and for a curved (second-order) cell
        that of the straight cell through its vertices, which FFCx cannot evaluate."""
        mesh = self.mesh
        tdim = mesh.topology.dim
        cells = mesh.topology.index_map(tdim)
        local = np.arange(cells.size_local + cells.num_ghosts, dtype=np.int32)
        corners = entities_to_geometry(mesh, tdim, local)[:, :cell_num_vertices(mesh.topology.cell_type)]
        x = mesh.geometry.x[corners]  # (cells, vertices, 3); basix numbers vertices first
        d2 = np.zeros(len(local))
        for a in range(x.shape[1]):
            for b in range(a + 1, x.shape[1]):
                e = x[:, a] - x[:, b]
                d2 = np.maximum(d2, e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1] + e[:, 2] * e[:, 2])
        h = fem.Function(fem.functionspace(mesh, ("DG", 0)), name="cell_diameter")
        h.x.array[h.function_space.dofmap.list[local, 0]] = np.sqrt(d2)
        return h

    def tag(self, name: str) -> int:
        if name not in self.boundaries:
            raise KeyError(f"boundary '{name}' is not in the mesh; it has "
                           f"{sorted(self.boundaries)}")
        return self.boundaries[name]


def _from_meshdata(data) -> GasMesh:
    names = {name: group.tag for name, group in data.physical_groups.items()
             if group.dim == data.mesh.topology.dim - 1}
    if data.facet_tags is None or not names:
        raise ValueError("the mesh has no named boundary (facet) physical groups; add "
                         "gmsh physical groups such as 'inlet', 'outlet', 'walls'")
    return GasMesh(data.mesh, data.facet_tags, names)


def slab_partitioner(axis: int, comm: MPI.Comm, rank: int = 0, load=None):
    """A dolfinx cell partitioner for the current gmsh model: slabs along `axis` (by
    cell centroid) with equal numbers of cells per rank, or, given `load` (the
    coordinates along `axis` of the particles, say), equal shares of the load. Equal
    cells even out a box's bed filled to any height, which the graph partitioner
    (fewest cut faces: slabs across the height of a tall box) does not; a vessel whose
    cross-section varies along the axis (a cylinder, a cone) needs the load's
    quantiles, or its end slabs hold few particles."""
    nodes = dolfinx_gmsh.extract_geometry(gmsh.model) if comm.rank == rank else None

    def partition(comm, n_parts, cell_types, cells):
        conn = np.asarray(cells[0])
        if nodes is None or conn.size == 0:
            return graph.adjacencylist(np.zeros(0, dtype=np.int32))._cpp_object
        per_cell = cell_num_vertices(cell_types[0])
        centroid = nodes[conn.reshape(-1, per_cell)].mean(axis=1)[:, axis]
        if load is not None and len(load) >= n_parts:
            cuts = np.quantile(np.asarray(load, float), np.arange(1, n_parts) / n_parts)
            dest = np.searchsorted(cuts, centroid).astype(np.int32)
            if len(np.unique(dest)) == n_parts:  # (else: a load too narrow for the cells)
                return graph.adjacencylist(dest)._cpp_object
        order = np.argsort(centroid, kind="stable")
        dest = np.empty(len(order), dtype=np.int32)
        dest[order] = np.arange(len(order)) * n_parts // len(order)
        return graph.adjacencylist(dest)._cpp_object

    return partition


def mesh_from_gmsh_model(comm: MPI.Comm = MPI.COMM_WORLD, rank: int = 0,
                         slab_axis: int | None = None, slab_load=None) -> GasMesh:
    """The current gmsh model (built on `rank`) as a distributed dolfinx mesh; cells
    in slabs along `slab_axis` (see slab_partitioner; `slab_load` the coordinates to
    balance), or by dolfinx's graph partitioner (None)."""
    partitioner = None if slab_axis is None or comm.size == 1 else slab_partitioner(
        slab_axis, comm, rank, slab_load)
    return _from_meshdata(dolfinx_gmsh.model_to_mesh(gmsh.model, comm, rank,
                                                     gdim=_model_dimension(comm, rank),
                                                     partitioner=partitioner))


def _model_dimension(comm: MPI.Comm, rank: int) -> int:
    """3 for a volume mesh; 2 for a surface mesh in the plane z = 0 (a 2D domain, y
    up). A surface anywhere else, or curves only, are refused."""
    found = None
    if comm.rank == rank:
        dim = gmsh.model.getDimension()
        z = gmsh.model.mesh.getNodes()[1].reshape(-1, 3)[:, 2] if dim == 2 else np.zeros(1)
        found = (dim, float(np.abs(z).max(initial=0.0)))
    dim, z_max = comm.bcast(found, root=rank)
    if dim == 2 and z_max > 0.0:
        raise ValueError(f"the mesh is a surface with z up to {z_max:g}: a 2D gas domain "
                         f"must lie in the plane z = 0 (x, y; y up)")
    if dim not in (2, 3):
        raise ValueError(f"the mesh has {dim}D cells: the gas needs a 3D volume or a 2D "
                         f"surface in the plane z = 0")
    return dim


def read_msh(path: str | Path, comm: MPI.Comm = MPI.COMM_WORLD,
             slab_axis: int | None = None, slab_load=None) -> GasMesh:
    """Read a gmsh .msh file with physical groups (any vessel gmsh can mesh); for
    slab_axis and slab_load see mesh_from_gmsh_model."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh file not found: {path}")
    # (dolfinx's read_from_msh initialises and finalises gmsh itself, which would end
    # a session the caller holds)
    with gmsh_session():
        if comm.rank == 0:
            gmsh.model.add(path.stem)
            gmsh.merge(str(path))
        return mesh_from_gmsh_model(comm, 0, slab_axis, slab_load)


def box_mesh(size=(0.102, 0.306, 0.102), cells=(10, 30, 10), hexahedra: bool = True,
             comm: MPI.Comm = MPI.COMM_WORLD, slab_axis: int | None = None) -> GasMesh:
    """The box bed of meshes.box_bed, built on rank 0 and distributed (for slab_axis
    see mesh_from_gmsh_model); with two sizes and two cell counts, the 2D rectangle of
    meshes.box.rectangle (hexahedra=False: triangles)."""
    from meshes.box import box_bed, rectangle

    with gmsh_session():
        if comm.rank == 0:
            (rectangle if len(size) == 2 else box_bed)(size, cells, hexahedra)
        return mesh_from_gmsh_model(comm, 0, slab_axis)
