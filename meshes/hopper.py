"""A flat-bottomed silo: a cylinder (axis y) whose floor has a central orifice.
Physical groups "orifice" (the hole, radius `orifice_radius`), "floor" (the rest of
the base), "walls" (the side), "top" and the volume "gas". For a DEM-only discharge
the floor and walls are the particle walls and particles leave through the orifice."""

from __future__ import annotations

import math
from pathlib import Path

import gmsh

from meshes.tagging import area, end_cap, mesh_and_write, name_boundaries, require_positive

BOUNDARY_NAMES = ("orifice", "floor", "walls", "top")


def silo(radius: float = 0.05, height: float = 0.2, orifice_radius: float = 0.01,
         h: float = 0.008, orifice_h: float | None = None,
         path: str | Path | None = None) -> None:
    """Build (and write to `path`) the silo in the current gmsh model; tetrahedra ~h,
    and ~orifice_h on the orifice (default orifice_radius / 4: its area to ~1 %; a
    decomposed run needs cells no smaller than the particles' contact cut-off)."""
    require_positive(radius=radius, height=height, orifice_radius=orifice_radius, h=h,
                     orifice_h=orifice_h or 1.0)
    if not orifice_radius < radius:
        raise ValueError(f"orifice_radius ({orifice_radius} m) must be below radius "
                         f"({radius} m)")
    gmsh.model.add("silo")
    occ = gmsh.model.occ
    body = occ.addCylinder(0, 0, 0, 0, height, 0, radius)
    hole = occ.addDisk(0, 0, 0, orifice_radius, orifice_radius,
                       zAxis=[0, 1, 0], xAxis=[1, 0, 0])
    pieces, _ = occ.fragment([(3, body)], [(2, hole)])
    occ.synchronize()
    volume = next(tag for dim, tag in pieces if dim == 3)

    hole_area = math.pi * orifice_radius ** 2

    def name_of(surface: int) -> str:
        cap = end_cap(surface, height)
        if cap == "bottom":
            return "orifice" if abs(area(surface) - hole_area) < 1e-6 * hole_area else "floor"
        return "top" if cap == "top" else "walls"

    groups = name_boundaries(volume, name_of)
    mesh_and_write(h, path, fine=(groups["orifice"], orifice_h or orifice_radius / 4))
