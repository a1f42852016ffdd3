"""Particle <-> field operators on the P1 (Q1) nodes of a gas mesh.

Deposition (particle -> field) spreads a particle quantity over the corners of its
cell with the cell's shape functions N_a(x_p): they are non-negative and sum to one,
so the total deposited equals the particles' total to round-off (conservation of
volume and of momentum exchange). Dividing a nodal sum by the node's lumped volume
int N_a dx turns it into a density: solid volume fraction, force per volume.
Interpolation (field -> particle) evaluates sum_a N_a(x_p) f_a, and gradients with
the shape-function gradients. In parallel, deposits land in owned and ghost dofs and
are summed with scatter_reverse(add); fields are read after scatter_forward.
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np
import ufl
from basix.ufl import element
from dolfinx import fem, la

from coupling.locate import ParticleLocator
from coupling.smoothing import HelmholtzFilter

#: Solid fraction is capped below 1 so the gas fraction stays positive: a node whose
#: deposited volume exceeds this (a coarse cell packed beyond random close packing,
#: or deposition onto a boundary node) is clamped and counted.
MAX_SOLID_FRACTION = 0.9


def assembled(form, space) -> np.ndarray:
    """A linear form's values at the owned and ghost dofs of `space` (summed over the
    ranks that share them), (dofs,) or (dofs, bs)."""
    f = fem.Function(space)
    fem.assemble_vector(f.x.array, form)
    f.x.scatter_reverse(la.InsertMode.add)
    f.x.scatter_forward()
    bs = space.dofmap.index_map_bs
    return f.x.array.copy() if bs == 1 else f.x.array.reshape(-1, bs).copy()


class FieldOperators:
    """Deposition and interpolation between particles and scalar/vector P1 fields.
    filter_length: None for the particle-centroid solid fraction, else the length L
    [m] of the Helmholtz filter that smooths it (coupling.smoothing)."""

    def __init__(self, locator: ParticleLocator, filter_length: float | None = None) -> None:
        self.locator = locator
        mesh = locator.mesh
        self.mesh = mesh
        cell = mesh.basix_cell()
        self.P1 = fem.functionspace(mesh, element("Lagrange", cell, 1))
        geom = np.asarray(mesh.geometry.dofmaps[0])
        dofs = np.asarray(self.P1.dofmap.list)
        if geom.shape != dofs.shape:
            raise ValueError("FieldOperators needs linear cells (P1 geometry)")
        # geometry node -> P1 dof: both follow the reference cell's vertex order
        self.node_to_dof = np.empty(locator.n_vertices, dtype=np.int64)
        self.node_to_dof[geom.ravel()] = dofs.ravel()
        # the node's share of the volume, V_a = int N_a by vertex quadrature (exact on
        # affine cells): a deposited density, a nodal sum over V_a, integrates back to it
        vertex_dx = ufl.dx(domain=mesh, scheme="vertex", degree=1)
        self.nodal_volume = assembled(fem.form(ufl.TestFunction(self.P1) * vertex_dx),
                                      self.P1)  # per dof
        self.clamped_nodes = 0
        self.filter = None if filter_length is None else HelmholtzFilter(self.P1, filter_length)

    # -- particle -> field ---------------------------------------------------------------
    def deposit(self, x: np.ndarray, cells: np.ndarray, values: np.ndarray) -> np.ndarray:
        """Sums of values (n,) or (n, m) per P1 dof (owned and ghosts, after the
        reverse scatter), shape (dofs,) or (dofs, m)."""
        vals = np.asarray(values, dtype=float)
        cols = vals.reshape(len(x), 1 if vals.ndim == 1 else vals.shape[1])  # (a rank may have none)
        out = np.zeros((len(self.node_to_dof), cols.shape[1]))
        nodal = np.zeros(self.locator.n_vertices)
        for j in range(cols.shape[1]):
            nodal[:] = 0.0
            skipped = self.locator._core.deposit(np.asarray(x, float).T, cells,
                                                 np.ascontiguousarray(cols[:, j]), nodal)
            if skipped:
                raise ValueError(f"{skipped} particles have no gas cell (outside the mesh); "
                                 "locate them first or remove them")
            out[self.node_to_dof, j] = nodal
        f = fem.Function(self.P1)
        for j in range(cols.shape[1]):
            f.x.array[:] = out[:, j]
            f.x.scatter_reverse(la.InsertMode.add)
            f.x.scatter_forward()
            out[:, j] = f.x.array
        return out[:, 0] if vals.ndim == 1 else out

    def spread(self, sums: np.ndarray) -> np.ndarray:
        """Nodal sums (dofs,) or (dofs, m), complete on the owned dofs, spread by the
        filter (unchanged without one): still sums, with the same total; divided by
        nodal_volume they are a density."""
        if self.filter is None:
            return sums
        if sums.ndim == 1:
            return self.nodal_volume * self.filter.apply(sums)
        return self.nodal_volume[:, None] * np.column_stack(
            [self.filter.apply(np.ascontiguousarray(sums[:, j])) for j in range(sums.shape[1])])

    def solid_fraction(self, x, radii, cells, target: fem.Function | None = None
                       ) -> fem.Function:
        """Solid volume fraction at the P1 nodes (particle-centroid, or smoothed with
        the filter), clamped to [0, MAX_SOLID_FRACTION] (clamped nodes counted in
        self.clamped_nodes)."""
        volume = 4.0 / 3.0 * np.pi * np.asarray(radii, float) ** 3
        deposited = self.deposit(x, cells, volume)
        phi = self.spread(deposited) / self.nodal_volume
        self.clamped_nodes = int(np.sum(phi > MAX_SOLID_FRACTION))
        out = target if target is not None else fem.Function(self.P1, name="solid_fraction")
        out.x.array[:] = np.minimum(phi, MAX_SOLID_FRACTION)
        return out

    # -- field -> particle -------------------------------------------------------------
    def _nodal(self, f: fem.Function) -> np.ndarray:
        bs = f.function_space.dofmap.index_map_bs
        if f.function_space.element.basix_element.degree != 1:
            raise ValueError("interpolate needs a P1/Q1 field; use Function.eval for others")
        return f.x.array.reshape(-1, bs)[self.node_to_dof]  # (vertices, bs)

    def interpolate(self, f: fem.Function, x: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """Values of a P1 field (scalar or vector) at the points: (n,) or (n, bs)."""
        nodal = self._nodal(f)
        out = np.empty((len(x), nodal.shape[1]))
        self.locator._core.interpolate(np.asarray(x, float).T, cells, nodal.T, out.T)
        return out[:, 0] if nodal.shape[1] == 1 else out

    def gradient(self, f: fem.Function, x: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """Gradient of a scalar P1 field at the points, (n, 3)."""
        nodal = self._nodal(f)
        if nodal.shape[1] != 1:
            raise ValueError("gradient needs a scalar field")
        out = np.empty((len(x), 3))
        self.locator._core.gradient(np.asarray(x, float).T, cells,
                                    np.ascontiguousarray(nodal[:, 0]), out.T)
        return out
