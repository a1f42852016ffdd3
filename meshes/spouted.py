"""A conical spouted bed: a cone from a central jet inlet of radius `inlet_radius` at
y = 0 widening to `radius` at `cone_height`, then a cylinder up to `height`. Physical
groups "inlet" (the jet), "outlet" (the top), "walls" (cone and cylinder) and the
volume "gas"."""

from __future__ import annotations

from pathlib import Path

import gmsh

from meshes.tagging import end_cap, mesh_and_write, name_boundaries, require_positive

BOUNDARY_NAMES = ("inlet", "outlet", "walls")


def spouted_bed(radius: float = 0.075, cone_height: float = 0.1, height: float = 0.35,
                inlet_radius: float = 0.01, h: float = 0.01, inlet_h: float | None = None,
                path: str | Path | None = None) -> None:
    """Build (and write to `path`) the bed in the current gmsh model; tetrahedra ~h,
    and ~inlet_h on the jet (default inlet_radius / 4: its area to ~1 %; a coupled
    run needs cells no smaller than its particles, see coupling.partition)."""
    require_positive(radius=radius, cone_height=cone_height, height=height,
                     inlet_radius=inlet_radius, h=h)
    if not inlet_radius < radius:
        raise ValueError(f"inlet_radius ({inlet_radius} m) must be below radius ({radius} m)")
    if not cone_height < height:
        raise ValueError(f"cone_height ({cone_height} m) must be below height ({height} m)")
    gmsh.model.add("spouted_bed")
    occ = gmsh.model.occ
    cone = occ.addCone(0, 0, 0, 0, cone_height, 0, inlet_radius, radius)
    column = occ.addCylinder(0, cone_height, 0, 0, height - cone_height, 0, radius)
    fused, _ = occ.fuse([(3, cone)], [(3, column)])
    occ.synchronize()

    def name_of(surface: int) -> str:
        return {"bottom": "inlet", "top": "outlet"}.get(end_cap(surface, height), "walls")

    groups = name_boundaries(fused[0][1], name_of)
    mesh_and_write(h, path, fine=(groups["inlet"], inlet_h or inlet_radius / 4))
