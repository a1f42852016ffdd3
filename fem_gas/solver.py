"""Volume-averaged incompressible gas flow, "model A" (pressure shared by both phases),
for the superficial velocity j = eps u (u: the interstitial velocity) and pressure p
given the gas fraction eps, the implicit drag coefficient beta, the solid velocity
v_s and a body force f:

    rho [d j/dt + div(j (x) u)] = -eps grad p + div(eps tau(u)) - beta (u - v_s)
                                  + f + eps rho g,      d(eps)/dt + div j = 0.

Discretisations in fem_gas.forms; the model, its weak form and the solver choices
are derived in docs/theory/vans.md.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx/petsc4py)
import numpy as np
import ufl
from basix.ufl import element
from dolfinx import fem
from petsc4py import PETSc

from fem_gas.boundary import Inlet, Outlet, Slip, Velocity, Wall, parse_boundary, vector_values
from fem_gas.failure_report import failure_report
from fem_gas.forms import (DISCRETISATIONS, QUADRATURE_DEGREE, FormFields, subscale_update,
                           vans_forms)
from fem_gas.linear_system import LinearSystem, layout_of
from fem_gas.mesh_io import GasMesh
from fem_gas.properties import GasProperties
from fem_gas.solver_options import DIRECT
from fem_gas.solver_state import GasCheckpoint
from fem_gas.subscales import Subscales

#: The forms are compiled on the machine that runs them: tune the kernels for it.
#: Reassociation lets the compiler vectorise the quadrature sums (matrix assembly
#: 0.178 -> 0.104 s on the paper's grid); -ffast-math itself is avoided because it
#: would also switch the whole process to flush-to-zero and drop NaN checks.
JIT_OPTIONS = {"cffi_extra_compile_args": [
    "-O3", "-march=native", "-g0", "-fno-math-errno", "-fno-trapping-math",
    "-fassociative-math", "-fno-signed-zeros", "-freciprocal-math"]}


class GasSolveError(RuntimeError):
    """A gas solve that did not converge: the message holds the step, the Krylov
    reason and residuals, and the likely cause. Its result is never used."""


@dataclass
class StepTiming:
    assemble_s: float = 0.0
    solve_s: float = 0.0
    steps: int = 0
    iterations: int = 0


class GasSolver(GasCheckpoint):
    """The gas of one mesh. Set fields with set_fields(), advance with step(dt) or
    solve_steady(); j (the unknown superficial velocity), u = j / eps (at the
    velocity's nodes) and p are dolfinx Functions.

    discretisation: "equal-order" (default: Q1/Q1 or P1/P1 stabilised, cheap) or
        "taylor-hood" (Q2/Q1, P2/P1: more accurate per unknown, ~10x dearer per cell).
    field_degree: Lagrange degree of the given fields (default: the velocity's).
    boundaries: {name: condition} for every named boundary group of the mesh, a
        condition being "inlet", "outlet", "wall", "slip" or an object from
        fem_gas.boundary (Inlet(velocity=...), Velocity(value) ...).
    momentum_source, mass_source: optional UFL expressions added to the right-hand
        sides (for manufactured solutions; they may use Constants the caller updates).
    petsc_options: KSP/PC options (default: MUMPS LU, DIRECT; see also LAGGED_LU).
    refactor_every, refactor_above: with a preconditioner that can be kept
        (LAGGED_LU), rebuild it every `refactor_every` solves (1: every solve) or
        after a solve that took more than `refactor_above` Krylov iterations.
    """

    def __init__(self, gas_mesh: GasMesh, properties: GasProperties | None = None,
                 boundaries: dict | None = None, *, convection: bool = True,
                 discretisation: str = "equal-order", field_degree: int | None = None,
                 momentum_source=None,
                 mass_source=None, petsc_options: dict | None = None,
                 refactor_every: int = 1, refactor_above: int = 8,
                 name: str = "gas") -> None:
        if refactor_every < 1:
            raise ValueError(f"refactor_every must be >= 1, got {refactor_every}")
        if refactor_above < 1:
            raise ValueError(f"refactor_above must be >= 1, got {refactor_above}")
        self.refactor_every, self.refactor_above = refactor_every, refactor_above
        self._since_factor = 0
        if discretisation not in DISCRETISATIONS:
            raise ValueError(f"discretisation must be one of {DISCRETISATIONS}, got "
                             f"{discretisation!r}")
        self.discretisation = discretisation
        self.gas_mesh = gas_mesh
        self.props = properties or GasProperties()
        mesh = gas_mesh.mesh
        self.mesh = mesh
        self.dim = dim = mesh.geometry.dim  # 2 or 3; y is up
        self._gravity = self.props.gravity_vector(dim)
        cell = mesh.basix_cell()
        self._degree_u = 2 if discretisation == "taylor-hood" else 1
        self.V = fem.functionspace(mesh, element("Lagrange", cell, self._degree_u, shape=(dim,)))
        self.Q = fem.functionspace(mesh, element("Lagrange", cell, 1))
        self._layout = layout_of(discretisation, self.V, self.Q)
        # Given fields (eps, beta, v_s, f) live in Lagrange spaces of `field_degree`
        # (default: the velocity's). Note that div(eps u) sees grad(eps): a degree-1 eps
        # costs the velocity its second order in L2 when eps varies (observed 1.7).
        kf = self._degree_u if field_degree is None else int(field_degree)
        self.E = fem.functionspace(mesh, element("Lagrange", cell, kf))
        self.S = fem.functionspace(mesh, element("Lagrange", cell, kf, shape=(dim,)))
        self.j, self.u = fem.Function(self.V, name="j"), fem.Function(self.V, name="u")
        self.p = fem.Function(self.Q, name="p")
        self._j_n, self._j_nm1, self._w = (fem.Function(self.V) for _ in range(3))
        # fields given by the caller (gas fraction at the new and old levels, drag)
        self.eps = fem.Function(self.E, name="eps")
        self.eps.x.array[:] = 1.0
        self._eps_n, self._eps_nm1 = fem.Function(self.E), fem.Function(self.E)
        # eps at the velocity's nodes: u = j / eps there
        self._eps_at_u = self.eps if kf == self._degree_u else fem.Function(
            fem.functionspace(mesh, element("Lagrange", cell, self._degree_u)))
        self._eps_n.x.array[:] = 1.0
        self._eps_nm1.x.array[:] = 1.0
        self.beta = fem.Function(self.E, name="beta")
        self.solid_velocity = fem.Function(self.S, name="solid_velocity")
        self.body_force = fem.Function(self.S, name="body_force")
        self.time = 0.0
        self.steps = 0
        self._dt = 0.0
        self.timing = StepTiming()
        self._c = [fem.Constant(mesh, PETSc.ScalarType(0.0)) for _ in range(3)]  # BDF
        self._conv = fem.Constant(mesh, PETSc.ScalarType(1.0 if convection else 0.0))
        self._subscales = (Subscales(mesh, QUADRATURE_DEGREE[discretisation], dim)
                           if discretisation == "equal-order" else None)

        names = set(gas_mesh.boundaries)
        given = boundaries or {}
        unknown = set(given) - names
        if unknown:
            raise ValueError(f"boundary conditions for {sorted(unknown)}, which the mesh "
                             f"does not have; its boundaries are {sorted(names)}")
        missing = names - set(given)
        if missing:
            raise ValueError(f"no condition for boundary {sorted(missing)}; give one of "
                             f"'inlet', 'outlet', 'wall', 'slip' for each")
        self.boundaries = {n: parse_boundary(n, s) for n, s in given.items()}
        self._build_bcs()
        self._system = self._build_system(momentum_source, mass_source,
                                          DIRECT if petsc_options is None else petsc_options,
                                          prefix=f"{name}_{id(self)}_")
        self.ksp = self._system.ksp

    # -- boundary conditions ----------------------------------------------------------
    def _build_bcs(self) -> None:
        mesh, tags = self.mesh, self.gas_mesh.facet_tags
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        self._bc_values = []  # (Function, condition) refreshed at every step
        self.bcs = []
        for name, cond in self.boundaries.items():
            if isinstance(cond, (Outlet, Slip)) or (isinstance(cond, Wall) and cond.weak):
                continue
            g = fem.Function(self.V)
            if not isinstance(cond, Wall):
                value = cond.velocity if isinstance(cond, Inlet) else cond.value
                if not isinstance(value, ufl.core.expr.Expr):  # refused now, not at step 1
                    vector_values(value, np.zeros((3, 1)), self.dim)
                self._bc_values.append((g, cond))
            self.bcs += self._layout.velocity_bcs(g, tags.find(self.gas_mesh.tag(name)), fdim)
        self._has_outlet = any(isinstance(c, Outlet) for c in self.boundaries.values())
        if not self._has_outlet:
            # without an outlet the pressure is defined up to a constant: fix it at the
            # first pressure node of rank 0
            self._p_pin = fem.Function(self.Q)
            pin = np.array([0] if self.mesh.comm.rank == 0 else [], dtype=np.int32)
            self.bcs += self._layout.pressure_bcs(self._p_pin, pin)
            point = self.Q.tabulate_dof_coordinates()[0] if self.mesh.comm.rank == 0 else None
            self.pressure_reference_point = self.mesh.comm.bcast(point, root=0)

    def set_pressure_reference(self, value: float) -> None:
        """The pressure at pressure_reference_point, when no outlet fixes the level."""
        if self._has_outlet:
            raise ValueError("the outlet fixes the pressure level; no reference needed")
        self._p_pin.x.array[:] = value

    def _refresh_bc_values(self) -> None:
        for g, cond in self._bc_values:
            if isinstance(cond, Inlet):  # superficial already
                g.interpolate(lambda x: vector_values(cond.velocity, x, self.dim))
            elif isinstance(cond, Velocity):  # interstitial: j = eps u
                if isinstance(cond.value, ufl.core.expr.Expr):
                    g.interpolate(fem.Expression(cond.value, self.V.element.interpolation_points))
                else:
                    g.interpolate(lambda x: vector_values(cond.value, x, self.dim))
                g.x.array.reshape(-1, self.dim)[:] *= self._eps_at_nodes()[:, None]

    def _eps_at_nodes(self) -> np.ndarray:
        """eps at the velocity's nodes (this rank's, ghosts included)."""
        if self._eps_at_u is not self.eps:
            self._eps_at_u.interpolate(self.eps)
        return self._eps_at_u.x.array

    def _update_interstitial(self) -> None:
        """u = j / eps at the velocity's nodes: what the particles see, probes and
        output read."""
        self.j.x.scatter_forward()
        self.u.x.array.reshape(-1, self.dim)[:] = (
            self.j.x.array.reshape(-1, self.dim) / self._eps_at_nodes()[:, None])

    @property
    def subscale(self):
        """Equal order's velocity subscale u' at the cells' quadrature points, of the
        last solve (None for Taylor-Hood)."""
        return None if self._subscales is None else self._subscales.current

    @property
    def interstitial(self):
        """u = j / eps as a UFL expression: what the drag term of the forms reads."""
        return self.j / self.eps

    # -- forms ------------------------------------------------------------------------
    def _build_system(self, momentum_source, mass_source, opts: dict,
                      prefix: str) -> LinearSystem:
        self._fields = FormFields(
            j_n=self._j_n, j_nm1=self._j_nm1, w=self._w, eps=self.eps, eps_n=self._eps_n,
            eps_nm1=self._eps_nm1, beta=self.beta, solid_velocity=self.solid_velocity,
            body_force=self.body_force, bdf=self._c, convection=self._conv,
            gravity=fem.Constant(self.mesh, self._gravity.astype(PETSc.ScalarType)),
            cell_size=self.gas_mesh.cell_diameter(), density=self.props.density,
            viscosity=self.props.viscosity)
        if self._subscales is not None:
            self._fields.subscale = self._subscales.previous
            self._fields.subscale_rate = self._subscales.rate
            self._subscales.bind(subscale_update(self.j, self.p, self._fields, momentum_source),
                                 JIT_OPTIONS)
        self._sources = (momentum_source, mass_source)
        a, L = vans_forms(*self._layout.arguments(), self._fields, self.discretisation,
                          *self._sources, *self._boundary_terms())
        return LinearSystem(self._layout, a, L, self.bcs, opts, prefix, JIT_OPTIONS)

    def _boundary_terms(self, leave_out: str | None = None) -> tuple[list, list, list]:
        """The (slip, weak wall, outlet) boundary terms of vans_forms, but those of the
        boundary `leave_out`."""
        # The boundary terms (Nitsche walls, backflow, tractions) at the cells' own
        # quadrature degree: on hexahedra exact for their products of eps, grad u and
        # v (2 x 2 points per facet for Q1), on tetrahedra as inexact as the cells'.
        # UFL's own estimate for Q1 asks for far more points, and the weak walls'
        # 1,200 facets then cost as much as the 3,000 cells (velocity block 71 -> 42
        # ms on the paper's grid).
        ds = ufl.Measure("ds", domain=self.mesh, subdomain_data=self.gas_mesh.facet_tags,
                         metadata={"quadrature_degree": QUADRATURE_DEGREE[self.discretisation]})
        terms = {n: c for n, c in self.boundaries.items() if n != leave_out}
        slips = [(ds(self.gas_mesh.tag(n)), c.penalty) for n, c in terms.items()
                 if isinstance(c, Slip)]
        weak = [(ds(self.gas_mesh.tag(n)), c.penalty) for n, c in terms.items()
                if isinstance(c, Wall) and c.weak]
        outlets = [(ds(self.gas_mesh.tag(n)), c.traction) for n, c in terms.items()
                   if isinstance(c, Outlet)]
        return slips, weak, outlets

    def momentum_residual(self, leave_out: str | None = None):
        """The discrete momentum equations at the current solution as a linear form in
        the velocity test function v: r(v) = a((u, p), v) - L(v), without the boundary
        terms of the group `leave_out`. It vanishes for every v the solve was free to
        choose; at the unknowns on a boundary with a given velocity, or on `leave_out`
        with its terms left out, it is the force the gas exerts there
        (fem_gas.measures.boundary_force)."""
        test = (ufl.TestFunction(self.V), ufl.TestFunction(self.Q))
        (a_u, _), (L_u, _) = vans_forms((self.j, self.p), test, self._fields,
                                        self.discretisation, *self._sources,
                                        *self._boundary_terms(leave_out))
        return sum(f for f in a_u if f is not None) - L_u

    # -- fields -----------------------------------------------------------------------
    def set_fields(self, eps=None, beta=None, solid_velocity=None, body_force=None) -> None:
        """Fields at the new time level: a number, a dolfinx Function, a UFL expression
        or a callable x -> values. eps must lie in (0, 1], beta >= 0."""
        for target, value, label in ((self.eps, eps, "eps"), (self.beta, beta, "beta"),
                                     (self.solid_velocity, solid_velocity, "solid_velocity"),
                                     (self.body_force, body_force, "body_force")):
            if value is None:
                continue
            if isinstance(value, ufl.core.expr.Expr) and not isinstance(value, fem.Function):
                target.interpolate(fem.Expression(
                    value, target.function_space.element.interpolation_points))
            elif isinstance(value, fem.Function) or callable(value):
                target.interpolate(value)
            else:
                arr = np.asarray(value, dtype=float).ravel()
                bs = target.function_space.dofmap.index_map_bs
                if arr.size == bs:
                    arr = np.tile(arr, target.x.array.size // bs)
                elif arr.size != target.x.array.size:
                    raise ValueError(f"{label}: give a number (or {bs} components), a "
                                     f"function or {target.x.array.size} dof values; got "
                                     f"{arr.size} values")
                target.x.array[:] = arr
        if self.steps == 0 and eps is not None:
            # the run starts from this state: no spurious d(eps)/dt at the first step
            self._eps_n.x.array[:] = self.eps.x.array
            self._eps_nm1.x.array[:] = self.eps.x.array
        for f in (self.eps, self.beta, self.solid_velocity, self.body_force):
            if not np.isfinite(f.x.array).all():
                raise ValueError(f"{f.name}: {int((~np.isfinite(f.x.array)).sum())} values "
                                 f"are NaN or inf")
        e = self.eps.x.array
        if e.size and (e.min() <= 0.0 or e.max() > 1.0 + 1e-12):
            raise ValueError(f"gas fraction eps must lie in (0, 1]; got [{e.min():.3g}, "
                             f"{e.max():.3g}]")
        if self.beta.x.array.size and self.beta.x.array.min() < 0.0:
            raise ValueError("drag coefficient beta must be >= 0")

    def set_initial_velocity(self, value) -> None:
        """Initial interstitial gas velocity (a Function, UFL expression or callable
        x -> values), for the gas fraction set last."""
        if isinstance(value, ufl.core.expr.Expr) and not isinstance(value, fem.Function):
            value = fem.Expression(value, self.V.element.interpolation_points)
        self.u.interpolate(value)
        self.j.x.array.reshape(-1, self.dim)[:] = (
            self.u.x.array.reshape(-1, self.dim) * self._eps_at_nodes()[:, None])
        self._j_n.x.array[:] = self._j_nm1.x.array[:] = self.j.x.array

    # -- stepping ---------------------------------------------------------------------
    def step(self, dt: float) -> None:
        """Advance by dt: BDF1 on the first step, BDF2 after."""
        if not dt > 0:
            raise ValueError(f"gas time step must be > 0 (s), got {dt}")
        bdf2 = self.steps > 0
        self._dt = dt
        c = (1.5 / dt, -2.0 / dt, 0.5 / dt) if bdf2 else (1.0 / dt, -1.0 / dt, 0.0)
        for const, val in zip(self._c, c):
            const.value = val
        if self._subscales is not None:
            self._subscales.start_step(dt)
        # convection about the extrapolated velocity
        un, unm1 = self._j_n.x.array, self._j_nm1.x.array
        self._w.x.array[:] = 2.0 * un - unm1 if bdf2 else un
        self.time += dt
        self._solve_linear()
        if self._subscales is not None:
            self._subscales.advance()
        # shift the histories
        self._j_nm1.x.array[:] = un
        self._j_n.x.array[:] = self.j.x.array
        self._eps_nm1.x.array[:] = self._eps_n.x.array
        self._eps_n.x.array[:] = self.eps.x.array
        self.steps += 1

    def solve_steady(self, rtol: float = 1e-10, max_iterations: int = 50) -> int:
        """Steady state for the current fields (no time derivative), by Picard
        iteration on the convection velocity; returns the iterations used."""
        for const in self._c:
            const.value = 0.0
        if self._subscales is not None:
            self._subscales.start_step(None)
        for it in range(1, max_iterations + 1):
            self._w.x.array[:] = self.j.x.array
            before = self.j.x.petsc_vec.copy()
            self._solve_linear()
            change = (self.j.x.petsc_vec - before).norm()
            scale = self.j.x.petsc_vec.norm()
            if change <= rtol * max(scale, 1e-300) or not self._conv.value:
                self._j_n.x.array[:] = self._j_nm1.x.array[:] = self.j.x.array
                if self._subscales is not None:
                    self._subscales.advance()
                return it
        raise RuntimeError(f"steady gas solve: Picard did not converge in {max_iterations} "
                           f"iterations (last relative change {change / scale:.3g}); lower "
                           f"the Reynolds number or step in time instead")

    def _solve_linear(self) -> None:
        self._refresh_bc_values()
        t0 = time.perf_counter()
        self._system.assemble()
        t1 = time.perf_counter()
        refactor = (self._since_factor % self.refactor_every == 0
                    or self.ksp.getIterationNumber() > self.refactor_above)
        self._since_factor = 1 if refactor else self._since_factor + 1
        try:  # from the convection velocity (the extrapolated u) and the last p
            self._system.solve(self._w, self.p, keep_preconditioner=not refactor)
        except PETSc.Error:
            raise GasSolveError(self._failure_report()) from None
        if self.ksp.getConvergedReason() <= 0:
            raise GasSolveError(self._failure_report())
        self._system.distribute(self.j, self.p)
        self._update_interstitial()
        self.timing.assemble_s += t1 - t0
        self.timing.solve_s += time.perf_counter() - t1
        self.timing.steps += 1
        self.timing.iterations += self.ksp.getIterationNumber()

    def _failure_report(self) -> str:
        u_n = self._j_n.x.array.reshape(-1, self.dim) / self._eps_at_nodes()[:, None]
        return failure_report(self.ksp, self.mesh, u_n,
                              self._dt if self._c[0].value else 0.0,  # 0: a steady solve
                              (self._system.b.array_r, self.eps.x.array, self.beta.x.array,
                               self._j_n.x.array), self.eps.x.array, self.steps + 1, self.time)

    # -- output -----------------------------------------------------------------------
    def writer(self, folder: str | Path):
        """ParaView output of this solver's fields (fem_gas.writer.GasWriter)."""
        from fem_gas.writer import GasWriter

        return GasWriter(self, Path(folder))
