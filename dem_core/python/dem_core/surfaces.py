"""Triangle surfaces as particle walls: from arrays or any mesh file meshio reads."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dem_core import _core


class TriangleSurface:
    """A static triangulated wall. Spheres touching it use the contact law with
    m_eff = m; seams between triangles (edges, vertices) give one contact, not several.
    """

    def __init__(self, vertices, triangles) -> None:
        v = np.asarray(vertices, dtype=float)
        t = np.asarray(triangles, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError(f"surface vertices must have shape (n, 3), got {v.shape}")
        if t.ndim != 2 or t.shape[1] != 3:
            raise ValueError(f"surface triangles must have shape (m, 3), got {t.shape}")
        self.vertices, self.triangles = v, t
        self._core = _core.TriangleMesh(v, t)

    @classmethod
    def from_file(cls, path: str | Path, scale: float = 1.0,
                  groups: list[str] | None = None) -> "TriangleSurface":
        """Read the triangles of a mesh file (gmsh .msh, .stl, .vtk, ...) with meshio;
        `groups`: only those of these gmsh physical groups (e.g. ["walls"] of a vessel
        mesh, whose inlet and outlet are no particle walls)."""
        import meshio

        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"surface mesh file not found: {path}")
        mesh = meshio.read(path)
        keep = None
        if groups is not None:
            named = {name: tag for name, (tag, dim) in mesh.field_data.items() if dim == 2}
            missing = sorted(set(groups) - set(named))
            if missing:
                raise ValueError(f"{path} has no surface group {missing}; it has "
                                 f"{sorted(named)}")
            keep = {named[g] for g in groups}
        tris = []
        for k, block in enumerate(mesh.cells):
            if block.type != "triangle":
                continue
            if keep is not None:
                tags = mesh.cell_data["gmsh:physical"][k]
                tris.append(block.data[np.isin(tags, list(keep))])
            else:
                tris.append(block.data)
        if not tris or not sum(len(t) for t in tris):
            raise ValueError(f"{path} holds no triangles{' in ' + str(groups) if groups else ''} "
                             f"(cell types: {sorted({c.type for c in mesh.cells})})")
        return cls(mesh.points[:, :3] * scale, np.concatenate(tris))
