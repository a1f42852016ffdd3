"""Meshes for the gas: from a gmsh model or a .msh file, with boundary names."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx/petsc4py)
import gmsh
from dolfinx.io import gmsh as dolfinx_gmsh
import numpy as np
from dolfinx.mesh import Mesh, MeshTags, entities_to_geometry
from mpi4py import MPI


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

    def tag(self, name: str) -> int:
        if name not in self.boundaries:
            raise KeyError(f"boundary '{name}' is not in the mesh; it has "
                           f"{sorted(self.boundaries)}")
        return self.boundaries[name]


@contextlib.contextmanager
def gmsh_session(verbose: bool = False):
    """gmsh initialised (quietly) for the duration of the block, on every rank."""
    already = gmsh.isInitialized()
    if not already:
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
    try:
        yield gmsh
    finally:
        if not already:
            gmsh.finalize()


def _from_meshdata(data) -> GasMesh:
    names = {name: group.tag for name, group in data.physical_groups.items()
             if group.dim == data.mesh.topology.dim - 1}
    if data.facet_tags is None or not names:
        raise ValueError("the mesh has no named boundary (facet) physical groups; add "
                         "gmsh physical groups such as 'inlet', 'outlet', 'walls'")
    return GasMesh(data.mesh, data.facet_tags, names)


def mesh_from_gmsh_model(comm: MPI.Comm = MPI.COMM_WORLD, rank: int = 0) -> GasMesh:
    """The current gmsh model (built on `rank`) as a distributed dolfinx mesh."""
    return _from_meshdata(dolfinx_gmsh.model_to_mesh(gmsh.model, comm, rank, gdim=3))


def read_msh(path: str | Path, comm: MPI.Comm = MPI.COMM_WORLD) -> GasMesh:
    """Read a gmsh .msh file with physical groups (any vessel gmsh can mesh)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh file not found: {path}")
    # (dolfinx's read_from_msh initialises and finalises gmsh itself, which would end
    # a session the caller holds)
    with gmsh_session():
        if comm.rank == 0:
            gmsh.model.add(path.stem)
            gmsh.merge(str(path))
        return mesh_from_gmsh_model(comm, 0)


def box_mesh(size=(0.102, 0.306, 0.102), cells=(10, 30, 10), hexahedra: bool = True,
             comm: MPI.Comm = MPI.COMM_WORLD) -> GasMesh:
    """The box bed of meshes.box_bed, built on rank 0 and distributed."""
    from meshes.box import box_bed

    with gmsh_session():
        if comm.rank == 0:
            box_bed(size, cells, hexahedra)
        return mesh_from_gmsh_model(comm, 0)
