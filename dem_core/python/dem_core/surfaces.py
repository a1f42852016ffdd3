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
    def from_file(cls, path: str | Path, scale: float = 1.0) -> "TriangleSurface":
        """Read the triangles of a mesh file (gmsh .msh, .stl, .vtk, ...) with meshio."""
        import meshio

        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"surface mesh file not found: {path}")
        mesh = meshio.read(path)
        tris = [c.data for c in mesh.cells if c.type == "triangle"]
        if not tris:
            raise ValueError(f"{path} holds no triangles (cell types: "
                             f"{sorted({c.type for c in mesh.cells})})")
        return cls(mesh.points[:, :3] * scale, np.concatenate(tris))
