"""Shared steps of the vessel generators: name the boundary surfaces of one gmsh
volume by a rule, set the mesh size, mesh and write."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Callable

import gmsh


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


def name_boundaries(volume: int, name_of: Callable[[int], str]) -> dict[str, list[int]]:
    """Physical groups: each boundary surface of `volume` under name_of(surface tag),
    and the volume as "gas". Returns {name: surfaces}."""
    groups: dict[str, list[int]] = {}
    for _, surface in gmsh.model.getBoundary([(3, volume)], oriented=False):
        groups.setdefault(name_of(surface), []).append(surface)
    for name, surfaces in groups.items():
        gmsh.model.addPhysicalGroup(2, surfaces, name=name)
    gmsh.model.addPhysicalGroup(3, [volume], name="gas")
    return groups


def mesh_and_write(h: float, path: str | Path | None,
                   fine: tuple[list[int], float] | None = None) -> None:
    """Tetrahedra of edge ~h, and ~fine[1] on the surfaces fine[0] (a small inlet or
    orifice, so that its area is meshed to ~1 %); written to `path` if given."""
    if not h > 0:
        raise ValueError(f"mesh size h must be > 0 (m), got {h}")
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 1)
    gmsh.model.mesh.setSize(gmsh.model.getEntities(0), h)
    if fine is not None:
        surfaces, size = fine
        points = gmsh.model.getBoundary([(2, s) for s in surfaces], combined=False,
                                        recursive=True)
        gmsh.model.mesh.setSize([p for p in points if p[0] == 0], min(h, size))
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    gmsh.model.mesh.generate(3)
    if path is not None:
        gmsh.write(str(path))


def end_cap(surface: int, height: float) -> str | None:
    """"bottom" or "top" for a flat surface at y = 0 or y = height, else None (by its
    centre of mass: OCC bounding boxes carry a tolerance)."""
    y = gmsh.model.occ.getCenterOfMass(2, surface)[1]
    if abs(y) < 1e-9 * height:
        return "bottom"
    return "top" if abs(y - height) < 1e-9 * height else None


def area(surface: int) -> float:
    return gmsh.model.occ.getMass(2, surface)


def require_positive(**values: float) -> None:
    for name, v in values.items():
        if not v > 0:
            raise ValueError(f"{name} must be > 0 (m), got {v}")


def geo_groups(path: str | Path) -> tuple[list[str], list[str]]:
    """(surface group names, volume group names) of a gmsh .geo script, without
    meshing it (inside a gmsh_session); ValueError when gmsh cannot read it."""
    try:
        gmsh.open(str(path))
    except Exception as e:  # gmsh raises a bare Exception with its log's last line
        raise ValueError(f"gmsh cannot read it ({e})") from None
    names = [sorted(gmsh.model.getPhysicalName(dim, tag)
                    for _, tag in gmsh.model.getPhysicalGroups(dim)) for dim in (2, 3)]
    return names[0], names[1]


def mesh_geo(path: str | Path, out: str | Path) -> None:
    """Mesh a gmsh .geo script in 3D and write it to `out` (inside a gmsh_session);
    ValueError when gmsh cannot."""
    try:
        gmsh.open(str(path))
        gmsh.model.mesh.generate(3)
        gmsh.write(str(out))
    except Exception as e:
        raise ValueError(f"gmsh cannot mesh it ({e})") from None
