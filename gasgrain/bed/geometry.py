"""The vessel as the particles see it, from its gmsh file alone (meshio and numpy; no
dolfinx, so a DEM-only scene stays free of the gas stack): its tetrahedra (is a point
inside?), its boundary groups as triangles (walls, and the planes of open
boundaries and inlets), and the clearance of a point from every wall."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dem_core import TriangleSurface, _core
from gasgrain.scene_schema import SceneError

#: Largest distance of a flat group's vertices from their mean plane, relative to
#: the group's extent: beyond it an open boundary or inlet has no one normal.
FLATNESS = 1e-6
#: Points tested against tetrahedra per chunk (bounds the memory of the test).
CHUNK = 200_000
#: Cells as tetrahedra (a hexahedron, gmsh's node order: six about its diagonal 0-6)
#: and faces as triangles, by their vertices' columns; second-order (curved) elements
#: by their corners, which come first: the particles see their straight-sided chords.
_TET, _HEX = [0, 1, 2, 3], [0, 1, 2, 6, 0, 2, 3, 6, 0, 3, 7, 6, 0, 7, 4, 6, 0, 4, 5, 6,
                            0, 5, 1, 6]
SPLIT_CELLS = {"tetra": _TET, "tetra10": _TET, "hexahedron": _HEX, "hexahedron20": _HEX,
               "hexahedron27": _HEX}
SPLIT_FACES = {"triangle": [0, 1, 2], "triangle6": [0, 1, 2], "quad": [0, 1, 2, 0, 2, 3],
               "quad8": [0, 1, 2, 0, 2, 3], "quad9": [0, 1, 2, 0, 2, 3]}


def mesh_vessel(scene, folder: Path, comm) -> Path:
    """The vessel's .msh: the scene's file; or, meshed to `folder` by rank 0, the
    generator's or the scene's .geo script's (their errors are the scene's), unless
    the folder holds it already (a run resumed goes on on the mesh it ran on)."""
    given = Path(scene.vessel.mesh) if scene.vessel.mesh else None
    if given is not None and given.suffix != ".geo":
        return given
    from meshes import VESSELS
    from meshes.tagging import gmsh_session, mesh_geo

    path = folder / "vessel.msh"
    problem = None
    if comm.rank == 0 and not path.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        try:
            with gmsh_session() as gmsh:
                # binary: the vertices as the generator placed them, to the last bit
                gmsh.option.setNumber("Mesh.Binary", 1)
                if given is not None:
                    mesh_geo(given, path)
                else:
                    VESSELS[scene.vessel.generator](path=path, **scene.vessel.parameters)
        except (ValueError, TypeError) as e:
            problem = (f"vessel.mesh = {str(given)!r}: {e}" if given is not None
                       else f"vessel.parameters = {scene.vessel.parameters}: {e}")
    problem = comm.bcast(problem)
    if problem:
        raise SceneError(problem)
    return path


class VesselGeometry:
    """points (n, 3), tets (m, 4), groups {name: triangles (k, 3)}."""

    def __init__(self, path: Path) -> None:
        import meshio

        mesh = meshio.read(path)
        self.path = path
        self.points = np.asarray(mesh.points[:, :3], float)
        tag_of = {name: tag for name, (tag, dim) in mesh.field_data.items() if dim == 2}
        tets, self.groups = [], {name: [] for name in tag_of}
        for k, block in enumerate(mesh.cells):
            if block.type in SPLIT_CELLS:
                tets.append(block.data[:, SPLIT_CELLS[block.type]].reshape(-1, 4))
            elif block.type in SPLIT_FACES:
                tags = mesh.cell_data["gmsh:physical"][k]
                for name, tag in tag_of.items():
                    faces = block.data[tags == tag]
                    self.groups[name].append(faces[:, SPLIT_FACES[block.type]].reshape(-1, 3))
        self.tets = np.concatenate(tets).astype(np.int64)
        self.groups = {n: np.concatenate(t) if t else np.zeros((0, 3), np.int64)
                       for n, t in self.groups.items()}
        self.lo, self.hi = self.points.min(axis=0), self.points.max(axis=0)
        self._grid = None
        self._sampled: dict = {}

    # -- inside the vessel --------------------------------------------------------------
    def contains(self, x: np.ndarray) -> np.ndarray:
        """True where a point lies in a tetrahedron (a uniform grid of tetrahedra's
        bounding boxes, then barycentric coordinates)."""
        x = np.asarray(x, float).reshape(-1, 3)
        inside = np.zeros(len(x), bool)
        for start in range(0, len(x), CHUNK):
            inside[start:start + CHUNK] = self._contains(x[start:start + CHUNK])
        return inside

    def _contains(self, x: np.ndarray) -> np.ndarray:
        origin, h, dims, cell_keys, cell_tets, v0, inverse = self._tet_grid()
        ijk = np.floor((x - origin) / h).astype(np.int64)
        ok = np.all((ijk >= 0) & (ijk < dims), axis=1)
        keys = np.where(ok, (ijk[:, 0] * dims[1] + ijk[:, 1]) * dims[2] + ijk[:, 2], -1)
        first = np.searchsorted(cell_keys, keys, "left")
        last = np.searchsorted(cell_keys, keys, "right")
        count = np.where(ok, last - first, 0)
        point = np.repeat(np.arange(len(x)), count)
        offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        tet = cell_tets[np.repeat(first, count) + offset]
        lam = np.einsum("pij,pj->pi", inverse[tet], x[point] - v0[tet])  # barycentric
        tol = -1e-12
        hit = np.all(lam >= tol, axis=1) & (lam.sum(axis=1) <= 1.0 - tol)
        inside = np.zeros(len(x), bool)
        inside[point[hit]] = True
        return inside

    def _tet_grid(self):
        """A uniform grid of the tetrahedra's typical size, each tetrahedron listed in
        every cell its box meets, and each one's first vertex and inverse edge matrix:
        (origin, h, dims, sorted cell keys, their tetrahedra, v0, inverse)."""
        if self._grid is None:
            v = self.points[self.tets]
            lo, hi = v.min(axis=1), v.max(axis=1)
            h = float(np.median((hi - lo).max(axis=1))) * (1.0 + 1e-9)
            dims = np.maximum(np.ceil((self.hi - self.lo) / h).astype(np.int64), 1)
            a, b = (np.floor((p - self.lo) / h).astype(np.int64).clip(0, dims - 1)
                    for p in (lo, hi))
            keys, tets = [], []
            for offset in np.ndindex(*((b - a).max(axis=0) + 1)):
                ijk = a + np.array(offset)
                meets = np.all(ijk <= b, axis=1)
                keys.append(((ijk[:, 0] * dims[1] + ijk[:, 1]) * dims[2] + ijk[:, 2])[meets])
                tets.append(np.flatnonzero(meets))
            keys, tets = np.concatenate(keys), np.concatenate(tets)
            order = np.argsort(keys, kind="stable")
            edges = np.stack([v[:, 1] - v[:, 0], v[:, 2] - v[:, 0], v[:, 3] - v[:, 0]], axis=2)
            self._grid = (self.lo, h, dims, keys[order], tets[order], v[:, 0],
                          np.linalg.inv(edges))
        return self._grid

    def smallest_edge(self) -> float:
        v = self.points[self.tets]
        return float(min(np.linalg.norm(v[:, i] - v[:, j], axis=1).min()
                         for i in range(4) for j in range(i + 1, 4)))

    # -- the walls --------------------------------------------------------------------
    def clear_of(self, groups: list[str], x: np.ndarray, radius: float) -> np.ndarray:
        """True where a sphere of `radius` at x touches no triangle of `groups`: the
        triangles sampled at spacing s, a centre farther than radius + s from every
        sample is farther than radius from the surface."""
        s = 0.25 * radius
        near = _core.points_near(np.ascontiguousarray(x), self._samples(tuple(groups), s),
                                 radius + s)
        return ~np.asarray(near, bool)

    def _samples(self, groups: tuple, s: float) -> np.ndarray:
        """Points on the groups' triangles no farther than s apart (kept per groups, s)."""
        if (groups, s) not in self._sampled:
            tris = np.concatenate([self.groups[g] for g in groups])
            corners = self.points[tris]
            samples = [corners.mean(axis=1)]
            edge = np.max(np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2), axis=1)
            for n in np.unique(np.ceil(edge / s).astype(int)):
                c = corners[np.ceil(edge / s).astype(int) == n]
                ij = np.array([(i, j) for i in range(n + 1) for j in range(n + 1 - i)]) / n
                w = np.column_stack([1.0 - ij.sum(axis=1), ij])  # barycentric weights
                samples.append(np.einsum("pk,tkd->tpd", w, c).reshape(-1, 3))
            self._sampled[(groups, s)] = np.concatenate(samples)
        return self._sampled[(groups, s)]

    def surface(self, groups: list[str]) -> TriangleSurface:
        return TriangleSurface(self.points, np.concatenate([self.groups[g] for g in groups]))

    def box_planes(self, groups: list[str]) -> list[tuple[np.ndarray, np.ndarray]] | None:
        """The walls `groups` as the planes (point, inward unit normal) of the faces of
        the vessel's bounding box they make, in the order x low, x high, y low, ...;
        None unless the vessel is its bounding box (equal volumes) and every face the
        groups touch is theirs whole. Plane contacts are exact where the triangles'
        are, and cost less (no triangle is searched)."""
        v = self.points[self.tets]
        volume = float(np.abs(np.einsum("ij,ij->i", np.cross(v[:, 1] - v[:, 0],
                                                             v[:, 2] - v[:, 0]),
                                        v[:, 3] - v[:, 0])).sum()) / 6.0
        size = self.hi - self.lo
        if not groups or abs(volume / np.prod(size) - 1.0) > 1e-9:
            return None
        tris = self.points[np.concatenate([self.groups[g] for g in groups])]
        areas = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]),
                                     axis=1)
        tol = 1e-9 * float(size.max())
        planes, covered = [], 0.0
        for axis in range(3):
            face_area = float(np.prod(np.delete(size, axis)))
            for side, (at, inward) in enumerate(((self.lo, 1.0), (self.hi, -1.0))):
                on = np.all(np.abs(tris[:, :, axis] - at[axis]) < tol, axis=1)
                if not on.any():
                    continue
                if abs(areas[on].sum() / face_area - 1.0) > 1e-9:
                    return None  # (part of the face is another group's: an orifice)
                planes.append((at.copy(), inward * np.eye(3)[axis]))
                covered += areas[on].sum()
        return planes if abs(covered / areas.sum() - 1.0) < 1e-9 else None

    def extent_along(self, direction: np.ndarray) -> tuple[float, float]:
        """The lowest and highest vertex along a unit vector."""
        along = self.points @ direction
        return float(along.min()), float(along.max())

    def triangle_areas(self, group: str) -> np.ndarray:
        tris = self.points[self.groups[group]]
        return 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]),
                                    axis=1)

    def plane(self, group: str) -> tuple[np.ndarray, np.ndarray, float]:
        """A flat group's (centroid, outward unit normal, area), or a SceneError."""
        tris = self.points[self.groups[group]]
        area = self.triangle_areas(group)
        centre = (tris.mean(axis=1) * area[:, None]).sum(axis=0) / area.sum()
        # the normal: the smallest principal axis of the group's vertices
        verts = self.points[np.unique(self.groups[group])]
        _, sv, vt = np.linalg.svd(verts - verts.mean(axis=0), full_matrices=False)
        normal = vt[-1]
        extent = float(np.ptp(verts, axis=0).max())
        off = float(np.abs((verts - centre) @ normal).max())
        if off > FLATNESS * max(extent, 1e-300) + 1e-12:
            raise SceneError(f"boundary group {group!r} is not flat (its vertices lie up to "
                             f"{off:.3g} m off their mean plane): an inlet or an open boundary "
                             f"must be a plane face, e.g. a distributor, an orifice or a lid")
        step = 1e-3 * max(extent, float(np.ptp(self.points, axis=0).max()) * 1e-3)
        if self.contains(centre + step * normal)[0]:
            normal = -normal
        return centre, normal, float(area.sum())
