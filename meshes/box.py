"""The paper's box bed (or any box) as a gmsh model: hexahedra (structured) or
tetrahedra, with physical groups "inlet" (y = 0), "outlet" (y = top), "walls" (the
four sides) and the volume "gas"; and its 2D counterpart, a rectangle in the plane
z = 0 (quadrilaterals or triangles; "walls" the two sides, the surface "gas")."""

from __future__ import annotations

from pathlib import Path

import gmsh

BOUNDARY_NAMES = ("inlet", "outlet", "walls")


def _check_grid(shape: str, size, cells, dim: int) -> None:
    if len(size) != dim or min(size) <= 0:
        raise ValueError(f"{shape} size must be {dim} lengths > 0 (m), got {size}")
    if len(cells) != dim or min(cells) < 1:
        raise ValueError(f"{shape} cells must be {dim} integers >= 1, got {cells}")


def _role(y: float, height: float) -> str:
    """The boundary group of a side whose centre is at height y: the floor is the
    inlet, the top the outlet, the rest walls."""
    if abs(y) < 1e-12 * height:
        return "inlet"
    return "outlet" if abs(y - height) < 1e-12 * height else "walls"


def box_bed(size=(0.102, 0.306, 0.102), cells=(10, 30, 10), hexahedra: bool = True,
            path: str | Path | None = None) -> None:
    """Build the box [0, size] (y up) in the current gmsh model with `cells` cells per
    axis (tetrahedra: that many edge divisions), and write it to `path` if given.
    gmsh must be initialised by the caller (see fem_gas.mesh_io.gmsh_session)."""
    _check_grid("box", size, cells, 3)
    gmsh.model.add("box_bed")
    box = gmsh.model.occ.addBox(0, 0, 0, *size)
    gmsh.model.occ.synchronize()
    faces = {"inlet": [], "outlet": [], "walls": []}
    for dim, tag in gmsh.model.getBoundary([(3, box)], oriented=False):
        faces[_role(gmsh.model.occ.getCenterOfMass(dim, tag)[1], size[1])].append(tag)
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


def rectangle(size=(0.1, 0.3), cells=(10, 30), quadrilaterals: bool = True,
              path: str | Path | None = None) -> None:
    """The rectangle [0, size] in the plane z = 0 (y up) in the current gmsh model, a 2D
    gas domain, with `cells` cells per axis (triangles: that many edge divisions)."""
    _check_grid("rectangle", size, cells, 2)
    gmsh.model.add("rectangle")
    surface = gmsh.model.occ.addRectangle(0, 0, 0, *size)
    gmsh.model.occ.synchronize()
    sides = {"inlet": [], "outlet": [], "walls": []}
    for _, tag in gmsh.model.getBoundary([(2, surface)], oriented=False):
        lo = gmsh.model.getBoundingBox(1, tag)
        along_x = lo[3] - lo[0] > lo[4] - lo[1]
        gmsh.model.mesh.setTransfiniteCurve(tag, cells[0 if along_x else 1] + 1)
        sides[_role(gmsh.model.occ.getCenterOfMass(1, tag)[1], size[1])].append(tag)
    for name in BOUNDARY_NAMES:
        gmsh.model.addPhysicalGroup(1, sides[name], name=name)
    gmsh.model.addPhysicalGroup(2, [surface], name="gas")
    gmsh.model.mesh.setTransfiniteSurface(surface)
    if quadrilaterals:
        gmsh.model.mesh.setRecombine(2, surface)
    gmsh.model.mesh.generate(2)
    if path is not None:
        gmsh.write(str(path))
