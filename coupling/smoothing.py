"""Smoothed deposition: a Helmholtz filter of length L on the P1 nodes.

The particle-centroid solid fraction jumps by a particle's whole volume as its centre
crosses a cell face; on cells only a few diameters wide that noise reaches the gas.
The filter spreads the deposited volume D_a over a length L in two passes, each
solving

    (M_L + l^2 K) phi = D,      l = L / sqrt(2), M_L the lumped (vertex) mass, K the
                                P1 stiffness,

i.e. phi - l^2 lap(phi) = phi_centroid with zero flux through the boundary (the second
pass's D is M_L phi of the first). Why this form:
  * conservative: K's rows sum to zero, so sum_a (M_L phi)_a = sum_a D_a: the
    smoothed field holds exactly the particles' volume (to the solver tolerance);
  * bounded: M_L + l^2 K is an M-matrix on boxes of hexahedra and on non-obtuse
    tetrahedra, so 0 <= phi <= max(centroid phi): smoothing never creates a solid
    fraction above what the centroid method gave (on obtuse tetrahedra phi may dip
    below 0 by a few 1e-7 of its maximum);
  * two passes, because one pass's kernel, the 3-D screened-Poisson Green's function
    exp(-r/l)/(4 pi l^2 r), is singular at r = 0: as the cells shrink, a particle's
    volume piles up at its centre again (on cells of half a diameter a frozen bed's
    nodes reached the 0.9 cap). Two passes convolve it with itself into
    exp(-r/l)/(8 pi l^3), bounded, so the smoothed field converges as the cells shrink;
  * the second moment is kept: each pass adds 2 l^2 per direction, 2 L^2 in all, as
    one pass at L (rms radius sqrt(6) L): a Gaussian filter of standard deviation
    sigma corresponds to L = sigma / sqrt(2).
The filter S (nodal sums to nodal sums, S = (M_L A^-1)^2, A symmetric) satisfies
S^T = M_L^-1 S M_L, which the exchange's momentum balance uses (coupling.exchange).
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np
import ufl
from dolfinx import fem, la
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc


#: Passes of the filter (module docstring: why two).
PASSES = 2


class HelmholtzFilter:
    """Solves (M_L + l^2 K) phi = D for the nodal sums D of a P1 space, `passes` times
    (l = L / sqrt(passes); the second pass's D is M_L phi of the first)."""

    def __init__(self, P1: fem.FunctionSpace, length: float, passes: int = PASSES) -> None:
        if not length > 0:
            raise ValueError(f"filter_length must be > 0 (m), got {length}; leave it out "
                             "for the particle-centroid method")
        self.length, self.passes = float(length), int(passes)
        u, v = ufl.TrialFunction(P1), ufl.TestFunction(P1)
        vertex_dx = ufl.dx(domain=P1.mesh, scheme="vertex", degree=1)
        lumped = fem.Function(P1)  # M_L's diagonal, summed over the ranks sharing a node
        fem.assemble_vector(lumped.x.array, fem.form(v * vertex_dx))
        lumped.x.scatter_reverse(la.InsertMode.add)
        self._lumped = lumped.x.array.copy()
        l2 = self.length ** 2 / self.passes
        a = fem.form(u * v * vertex_dx + l2 * ufl.inner(ufl.grad(u), ufl.grad(v)) * ufl.dx)
        self._A = fem_petsc.assemble_matrix(a)
        self._A.assemble()
        self._phi = fem.Function(P1)
        self._b = self._phi.x.petsc_vec.duplicate()
        self._ksp = PETSc.KSP().create(P1.mesh.comm)
        self._ksp.setOperators(self._A)
        self._ksp.setType("cg")
        self._ksp.getPC().setType("jacobi")
        # the conservation error is the sum of the residual: keep it at round-off
        self._ksp.setTolerances(rtol=1e-13, atol=0.0, max_it=1000)

    def apply(self, nodal_sums: np.ndarray) -> np.ndarray:
        """Smoothed density (owned and ghost dofs) of nodal sums D that are already
        complete (summed across ranks) on the owned dofs."""
        n_owned = self._phi.function_space.dofmap.index_map.size_local
        self._b.array[:] = nodal_sums[:n_owned]
        for k in range(self.passes):
            if k:
                self._b.array[:] = self._lumped[:n_owned] * self._phi.x.array[:n_owned]
            self._ksp.solve(self._b, self._phi.x.petsc_vec)
            reason = self._ksp.getConvergedReason()
            if reason < 0:
                raise RuntimeError(f"deposition filter: CG did not converge (reason {reason}, "
                                   f"residual {self._ksp.getResidualNorm():.3g})")
        self._phi.x.scatter_forward()
        return self._phi.x.array.copy()
