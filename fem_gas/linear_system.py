"""The gas's linear system at one step: how its unknowns are laid out, the boundary
values on that layout, assembly, and the Krylov solve with a kept preconditioner.
fem_gas.solver owns the model, the fields and the time stepping.

Equal order puts u and p at the same nodes, so they are one (d + 1)-component
Lagrange field in d dimensions (`NodalLayout`): one form, whose kernel evaluates eps,
w, beta and the stabilisation's tau once per cell for all blocks, and a matrix of
(d + 1) x (d + 1) node blocks (4 x 4 in 3D), inserted one block at a time (as block forms on V x Q, each entry is inserted
on its own: a third of the assembly on the paper's grid). Taylor-Hood's u and p live
on different nodes: block forms on V x Q (`BlockLayout`). See docs/theory/vans.md.
"""

from __future__ import annotations

import numpy as np
import ufl
from basix.ufl import element
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc


def _node_map(W, S) -> np.ndarray:
    """For each node of W, the node of S at the same place (both Lagrange spaces of the
    same degree on one mesh; read from the cells' dofmaps, not assumed equal)."""
    nodes = W.dofmap.index_map.size_local + W.dofmap.index_map.num_ghosts
    out = np.full(nodes, -1, dtype=np.int64)
    out[W.dofmap.list.ravel()] = S.dofmap.list.ravel()
    return out


class NodalLayout:
    """u and p at the same nodes (equal order): the unknown is U = (u, p) in P1^(d+1)."""

    #: Preconditioners (and factorisation packages) that take node-block storage
    #: (BAIJ: inserted, multiplied and factored a block at a time); the others (a
    #: field split, GAMG, hypre, SuperLU) get the matrix as AIJ.
    _ON_BLOCKS = {"lu", "ilu", "jacobi", "bjacobi", "sor", "none"}
    _PACKAGES_ON_BLOCKS = {"mumps", "petsc"}

    def matrix_kind(self, opts: dict) -> str:
        on_blocks = (opts.get("pc_type", "ilu") in self._ON_BLOCKS and
                     opts.get("pc_factor_mat_solver_type", "petsc") in self._PACKAGES_ON_BLOCKS)
        return "baij" if on_blocks else "mpi"

    def __init__(self, V, Q) -> None:
        mesh = V.mesh
        self.d = d = V.dofmap.index_map_bs  # velocity components
        self.W = fem.functionspace(mesh, element("Lagrange", mesh.basix_cell(), 1,
                                                 shape=(d + 1,)))
        self._v_node, self._q_node = _node_map(self.W, V), _node_map(self.W, Q)
        # each component's own space and, for its dofs, the dofs of W
        self._components = [(Wi, np.asarray(to_w).ravel()) for Wi, to_w in
                            (self.W.sub(i).collapse() for i in range(d + 1))]
        self._copies: list = []  # (source Function, component or None, target, index)

    def arguments(self):
        """((u, p) trial, (v, q) test) as UFL expressions of the one unknown."""
        d = self.d
        split = lambda z: (ufl.as_vector([z[i] for i in range(d)]), z[d])  # noqa: E731
        return split(ufl.TrialFunction(self.W)), split(ufl.TestFunction(self.W))

    def forms(self, a_blocks, L_blocks):
        return sum(f for row in a_blocks for f in row if f is not None), sum(L_blocks)

    def create_vector(self):
        return fem_petsc.create_vector(self.W)

    def velocity_bcs(self, g, facets, fdim: int) -> list:
        """u = g (a Function on V) on the facets: one condition per component."""
        bcs = []
        for i in range(self.d):
            Wi, to_w = self._components[i]
            dofs = fem.locate_dofs_topological((self.W.sub(i), Wi), fdim, facets)
            gi = fem.Function(Wi)
            self._copies.append((g, i, gi, self._v_node[to_w // (self.d + 1)]))
            bcs.append(fem.dirichletbc(gi, dofs, self.W.sub(i)))
        return bcs

    def pressure_bcs(self, value, q_dofs) -> list:
        """p = value (a Function on Q) at the Q dofs q_dofs."""
        Wp, to_w = self._components[self.d]
        q_of = self._q_node[to_w // (self.d + 1)]
        wp = np.flatnonzero(np.isin(q_of, q_dofs)).astype(np.int32)
        g = fem.Function(Wp)
        self._copies.append((value, None, g, q_of))
        return [fem.dirichletbc(g, [to_w[wp].astype(np.int32), wp], self.W.sub(self.d))]

    def lift(self, b, a, L, bcs) -> None:
        """The boundary values into b (after the copies of the values given on V, Q)."""
        for source, component, target, index in self._copies:
            values = source.x.array if component is None else \
                source.x.array.reshape(-1, self.d)[:, component]
            target.x.array[:] = values[index]
        fem_petsc.apply_lifting(b, [a], bcs=[bcs])
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fem_petsc.set_bc(b, bcs)

    def set_guess(self, x, u, p) -> None:
        d = self.d
        X = x.array.reshape(-1, d + 1)
        X[:, :d] = u.x.array.reshape(-1, d)[self._v_node[:X.shape[0]]]
        X[:, d] = p.x.array[self._q_node[:X.shape[0]]]

    def distribute(self, x, u, p) -> None:
        d = self.d
        with x.localForm() as loc:
            X = loc.array_r.reshape(-1, d + 1)
            u.x.array.reshape(-1, d)[self._v_node] = X[:, :d]
            p.x.array[self._q_node] = X[:, d]

    def field_rows(self, A) -> tuple[np.ndarray, np.ndarray]:
        """Global rows of this rank's owned u and p unknowns (for a field split)."""
        return nodal_field_rows(A, self.d)


def nodal_field_rows(A, d: int) -> tuple[np.ndarray, np.ndarray]:
    """Global rows of this rank's owned u and p unknowns of a matrix A laid out as
    NodalLayout's, d velocity components per node."""
    rows = np.arange(*A.getOwnershipRange(), dtype=np.int32)
    return rows[rows % (d + 1) != d], rows[rows % (d + 1) == d]


class BlockLayout:
    """u on V and p on Q (Taylor-Hood): block forms, u's unknowns first on each rank."""

    def matrix_kind(self, opts: dict) -> str:
        return "mpi"

    def __init__(self, V, Q) -> None:
        self.V, self.Q = V, Q

    def arguments(self):
        return ((ufl.TrialFunction(self.V), ufl.TrialFunction(self.Q)),
                (ufl.TestFunction(self.V), ufl.TestFunction(self.Q)))

    def forms(self, a_blocks, L_blocks):
        if a_blocks[1][1] is None:  # the assembler needs the diagonal block (a pinned p)
            zero = fem.Constant(self.Q.mesh, PETSc.ScalarType(0.0))
            a_blocks[1][1] = zero * ufl.TrialFunction(self.Q) * ufl.TestFunction(self.Q) * ufl.dx
        return a_blocks, L_blocks

    def create_vector(self):
        return fem_petsc.create_vector([self.V, self.Q], kind="mpi")

    def velocity_bcs(self, g, facets, fdim: int) -> list:
        return [fem.dirichletbc(g, fem.locate_dofs_topological(self.V, fdim, facets))]

    def pressure_bcs(self, value, q_dofs) -> list:
        return [fem.dirichletbc(value, np.asarray(q_dofs, dtype=np.int32))]

    def lift(self, b, a, L, bcs) -> None:
        fem_petsc.apply_lifting(b, a, bcs=fem.bcs_by_block(fem.extract_function_spaces(a, 1), bcs))
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fem_petsc.set_bc(b, fem.bcs_by_block(fem.extract_function_spaces(L), bcs))

    def set_guess(self, x, u, p) -> None:
        fem_petsc.assign([u, p], x)

    def distribute(self, x, u, p) -> None:
        fem_petsc.assign(x, [u, p])

    def field_rows(self, A) -> tuple[np.ndarray, np.ndarray]:
        n_u = self.V.dofmap.index_map.size_local * self.V.dofmap.index_map_bs
        n_p = self.Q.dofmap.index_map.size_local
        start = A.getOwnershipRange()[0]
        return (np.arange(start, start + n_u, dtype=np.int32),
                np.arange(start + n_u, start + n_u + n_p, dtype=np.int32))


def layout_of(discretisation: str, V, Q):
    """How a discretisation's unknowns are laid out."""
    return NodalLayout(V, Q) if discretisation == "equal-order" else BlockLayout(V, Q)


def configure_ksp(ksp, opts: dict, prefix: str, field_rows) -> None:
    """PETSc options `opts` for `ksp` (its operator set), under a prefix of its own;
    a field split gets the splits "u" and "p" of field_rows() (global rows of u, p)."""
    ksp.setOptionsPrefix(prefix)  # first: a field split's inner solvers inherit it
    if opts.get("pc_type") == "fieldsplit":
        comm = ksp.getOperators()[0].getComm()
        u_rows, p_rows = field_rows()
        ksp.getPC().setType("fieldsplit")  # before the splits: they belong to it
        ksp.getPC().setFieldSplitIS(("u", PETSc.IS().createGeneral(u_rows, comm=comm)),
                                    ("p", PETSc.IS().createGeneral(p_rows, comm=comm)))
    store = PETSc.Options()
    for k, val in opts.items():
        store[prefix + k] = val
    ksp.setFromOptions()
    # Each Krylov solve starts from a guess (LinearSystem.solve): with a kept LU on
    # the paper's grid, 2-3 iterations instead of 3-4 from zero.
    ksp.setInitialGuessNonzero(ksp.getType() != PETSc.KSP.Type.PREONLY)


class LinearSystem:
    """The assembled system of one layout and its Krylov solver; the preconditioner is
    kept between solves when the caller asks (see fem_gas.solver_options.LAGGED_LU)."""

    def __init__(self, layout, a_blocks, L_blocks, bcs: list, opts: dict, prefix: str,
                 jit_options: dict) -> None:
        self.layout, self.bcs = layout, bcs
        a, L = layout.forms(a_blocks, L_blocks)
        self.a = fem.form(a, jit_options=jit_options)
        self.L = fem.form(L, jit_options=jit_options)
        self.A = fem_petsc.create_matrix(self.a, kind=layout.matrix_kind(opts))
        self.b, self.x = layout.create_vector(), layout.create_vector()
        self.ksp = PETSc.KSP().create(self.A.getComm())
        self.ksp.setOperators(self.A)
        self.ksp.setConvergenceHistory()  # residuals of the last solve, for failure reports
        configure_ksp(self.ksp, opts, prefix, lambda: self.layout.field_rows(self.A))
        # A field split's inner solvers read their options when they are created, at
        # the first solve: the options stay until then. A system never solved (a run
        # stopped before its first step) would leave them, and PETSc would list them
        # as unused at exit: that list is switched off.
        self._unread_options = [prefix + k for k in opts]
        PETSc.Options()["options_left"] = 0

    def assemble(self) -> None:
        A, b = self.A, self.b
        A.zeroEntries()
        fem_petsc.assemble_matrix(A, self.a, bcs=self.bcs)
        A.assemble()
        with b.localForm() as loc:
            loc.set(0.0)
        fem_petsc.assemble_vector(b, self.L)
        self.layout.lift(b, self.a, self.L, self.bcs)

    def solve(self, guess_u, guess_p, keep_preconditioner: bool) -> None:
        """Solve A x = b from the guess (guess_u, guess_p); PETSc errors propagate."""
        self.layout.set_guess(self.x, guess_u, guess_p)
        self.ksp.getPC().setReusePreconditioner(keep_preconditioner)
        self.ksp.solve(self.b, self.x)
        if self._unread_options:
            store = PETSc.Options()
            for k in self._unread_options:
                del store[k]
            self._unread_options = []
        self.x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)

    def distribute(self, u, p) -> None:
        """The solution into the Functions u (on V) and p (on Q)."""
        self.layout.distribute(self.x, u, p)
