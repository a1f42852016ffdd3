"""A manufactured solution of the volume-averaged equations on the unit cube, with a
gas fraction varying between 0.5 and 0.9 and a drag coefficient varying in space
(`drag` sets its scale: 10 is viscous-dominated, 1000 a packed bed's regime):

    eps = 0.7 + 0.2 cos(pi x) cos(pi y) cos(pi z),   beta = drag (1 + x),
    u = curl(A) / eps  (so div(eps u) = 0),  A = 1/2 (sin pi y sin pi z, sin pi z sin pi x,
                                                      sin pi x sin pi y),
    p = cos(pi x) sin(pi y) sin(pi z),

optionally scaled in time by (1 + t/2)^2 for the time-accuracy test. The momentum
source that makes (u, p) exact is derived symbolically with UFL.
"""

from __future__ import annotations

import ufl
from dolfinx import fem
from petsc4py import PETSc

from fem_gas.boundary import Outlet, Velocity
from fem_gas.mesh_io import GasMesh, box_mesh
from fem_gas.solver import GasProperties, GasSolver

PROPS = GasProperties(density=1.0, viscosity=1.0, gravity=(0.0, 0.0, 0.0))


def exact_fields(mesh, t=None, drag=10.0):
    x = ufl.SpatialCoordinate(mesh)
    pi = ufl.pi
    s, c = ufl.sin, ufl.cos
    eps = 0.7 + 0.2 * c(pi * x[0]) * c(pi * x[1]) * c(pi * x[2])
    beta = drag * (1.0 + x[0])
    A = 0.5 * ufl.as_vector((s(pi * x[1]) * s(pi * x[2]), s(pi * x[2]) * s(pi * x[0]),
                             s(pi * x[0]) * s(pi * x[1])))
    scale = 1.0 if t is None else (1.0 + 0.5 * t) ** 2
    u = scale * ufl.curl(A) / eps
    p = scale * c(pi * x[0]) * s(pi * x[1]) * s(pi * x[2])
    return eps, beta, u, p


def momentum_source(eps, beta, u, p, props: GasProperties, dudt=None):
    rho, eta = props.density, props.viscosity
    tau = eta * (ufl.grad(u) + ufl.grad(u).T)
    f = (rho * ufl.div(eps * ufl.outer(u, u)) + eps * ufl.grad(p) - ufl.div(eps * tau)
         + beta * u)
    if dudt is not None:
        f += rho * eps * dudt
    return f


def manufactured_solver(gm: GasMesh, discretisation: str, time_dependent: bool = False,
                        field_degree: int = 2, drag: float = 10.0):
    """The solver set up for the manufactured problem; returns (solver, u_exact,
    p_exact, time Constant or None). eps and beta are given as degree-2 fields by
    default, so that the study measures the flow discretisation, not the data's."""
    mesh = gm.mesh
    t = fem.Constant(mesh, PETSc.ScalarType(0.0)) if time_dependent else None
    eps, beta, u, p = exact_fields(mesh, t, drag)
    dudt = None
    if time_dependent:  # d/dt of (1 + t/2)^2 is (1 + t/2)
        dudt = u * (1.0 + 0.5 * t) / (1.0 + 0.5 * t) ** 2
    f = momentum_source(eps, beta, u, p, PROPS, dudt)
    # velocity given on inlet and walls; the outlet takes the exact traction, which
    # also fixes the pressure level (with velocity everywhere, the net flux of the
    # interpolated boundary data would not vanish exactly and spoil the pressure)
    n = ufl.FacetNormal(mesh)
    eta = PROPS.viscosity
    traction = eps * (eta * (ufl.grad(u) + ufl.grad(u).T) - p * ufl.Identity(3)) * n
    conditions = {name: Velocity(u) for name in gm.boundaries}
    conditions["outlet"] = Outlet(traction=traction)
    solver = GasSolver(gm, PROPS, conditions,
                       discretisation=discretisation, field_degree=field_degree,
                       momentum_source=f)
    solver.set_fields(eps=eps, beta=beta)
    return solver, u, p, t


def manufactured_study(discretisation: str, hexahedra: bool, sizes, log=print):
    """The convergence study of this problem on unit cubes with `sizes` cells per edge."""
    from fem_gas.convergence import errors_against, run_study

    def solve(gm):
        solver, u, p, _ = manufactured_solver(gm, discretisation)
        its = solver.solve_steady(rtol=1e-9)
        dofs = 3 * solver.V.dofmap.index_map.size_global + solver.Q.dofmap.index_map.size_global
        log(f"  {dofs:7d} unknowns: steady in {its} Picard iterations")
        return dofs, errors_against(solver.u, solver.p, u, p)

    return run_study((unit_cube(n, hexahedra) for n in sizes), solve)


def unit_cube(n: int, hexahedra: bool) -> GasMesh:
    return box_mesh(size=(1.0, 1.0, 1.0), cells=(n, n, n), hexahedra=hexahedra)
