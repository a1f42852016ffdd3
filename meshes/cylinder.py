"""A cylindrical bed: axis y, base at y = 0, physical groups "inlet" (the base),
"outlet" (the top), "walls" (the side) and the volume "gas"."""

from __future__ import annotations

from pathlib import Path

import gmsh

from meshes.tagging import end_cap, mesh_and_write, name_boundaries, require_positive

BOUNDARY_NAMES = ("inlet", "outlet", "walls")


def cylinder_bed(radius: float = 0.05, height: float = 0.3, h: float = 0.01,
                 path: str | Path | None = None) -> None:
    """Build (and write to `path`) the bed in the current gmsh model (initialised by
    the caller, see fem_gas.mesh_io.gmsh_session); tetrahedra of size ~h."""
    require_positive(radius=radius, height=height, h=h)
    gmsh.model.add("cylinder_bed")
    volume = gmsh.model.occ.addCylinder(0, 0, 0, 0, height, 0, radius)
    gmsh.model.occ.synchronize()

    def name_of(surface: int) -> str:
        return {"bottom": "inlet", "top": "outlet"}.get(end_cap(surface, height), "walls")

    name_boundaries(volume, name_of)
    mesh_and_write(h, path)
