"""The paper's box bed (or any box) as a gmsh model: hexahedra (structured) or
tetrahedra, with physical groups "inlet" (y = 0), "outlet" (y = top), "walls" (the
four sides) and the volume "gas"."""

from __future__ import annotations

from pathlib import Path

import gmsh

BOUNDARY_NAMES = ("inlet", "outlet", "walls")


def box_bed(size=(0.102, 0.306, 0.102), cells=(10, 30, 10), hexahedra: bool = True,
            path: str | Path | None = None) -> None:
    """Build the box [0, size] (y up) in the current gmsh model with `cells` cells per
    axis (tetrahedra: that many edge divisions), and write it to `path` if given.
    gmsh must be initialised by the caller (see fem_gas.mesh_io.gmsh_session)."""
    if len(size) != 3 or min(size) <= 0:
        raise ValueError(f"box size must be three lengths > 0 (m), got {size}")
    if len(cells) != 3 or min(cells) < 1:
        raise ValueError(f"box cells must be three integers >= 1, got {cells}")
    gmsh.model.add("box_bed")
    box = gmsh.model.occ.addBox(0, 0, 0, *size)
    gmsh.model.occ.synchronize()
    faces = {"inlet": [], "outlet": [], "walls": []}
    for dim, tag in gmsh.model.getBoundary([(3, box)], oriented=False):
        y = gmsh.model.occ.getCenterOfMass(dim, tag)[1]
        key = "inlet" if abs(y) < 1e-12 * size[1] else (
            "outlet" if abs(y - size[1]) < 1e-12 * size[1] else "walls")
        faces[key].append(tag)
    for name in BOUNDARY_NAMES:
        gmsh.model.addPhysicalGroup(2, faces[name], name=name)
    gmsh.model.addPhysicalGroup(3, [box], name="gas")
    # every edge of the box is parallel to one axis: give it that axis' divisions
    for _, edge in gmsh.model.getEntities(1):
        lo = gmsh.model.getBoundingBox(1, edge)
        axis = max(range(3), key=lambda a: lo[a + 3] - lo[a])
        gmsh.model.mesh.setTransfiniteCurve(edge, cells[axis] + 1)
    if hexahedra:
        for _, face in gmsh.model.getEntities(2):
            gmsh.model.mesh.setTransfiniteSurface(face)
            gmsh.model.mesh.setRecombine(2, face)
        gmsh.model.mesh.setTransfiniteVolume(box)
    gmsh.model.mesh.generate(3)
    if path is not None:
        gmsh.write(str(path))
