"""Measures of a gas solution over all ranks: boundary means and forces, probes at
points and over planes, the flux through a layer of cells."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np
import ufl
from dolfinx import fem, la


def boundary_mean(gas, name: str) -> Callable[[], float]:
    """Area mean of the pressure over the boundary group `name` (all ranks), as a
    callable that reads the current solution."""
    gm = gas.gas_mesh
    ds = ufl.Measure("ds", domain=gas.mesh, subdomain_data=gm.facet_tags)(gm.tag(name))
    area, form = boundary_area(gm, name), fem.form(gas.p * ds)
    return lambda: gas.mesh.comm.allreduce(fem.assemble_scalar(form)) / area


def boundary_flux(gas, name: str) -> Callable[[], float]:
    """Superficial gas volume flow out through the boundary group `name`, the integral
    of j . n, j = eps u (n outward) [m^3/s; in 2D per unit depth], as a callable (all
    ranks)."""
    gm = gas.gas_mesh
    ds = ufl.Measure("ds", domain=gas.mesh, subdomain_data=gm.facet_tags)(gm.tag(name))
    form = fem.form(ufl.dot(gas.j, ufl.FacetNormal(gas.mesh)) * ds)
    return lambda: gas.mesh.comm.allreduce(fem.assemble_scalar(form))


def boundary_area(gas_mesh, name: str) -> float:
    """Area of the boundary group `name` of a GasMesh as meshed [m^2]."""
    mesh = gas_mesh.mesh
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=gas_mesh.facet_tags)(gas_mesh.tag(name))
    return mesh.comm.allreduce(fem.assemble_scalar(fem.form(fem.Constant(mesh, 1.0) * ds)))


def boundary_force(gas, name: str) -> Callable[[], np.ndarray]:
    """The force the gas exerts on the boundary group `name` [N, a vector of the
    mesh's dimension; in 2D per unit depth, N/m], as a callable that reads the current solution (all ranks).

    From the discrete momentum residual, not from the gradients of the solution: the
    residual at the velocity unknowns on the boundary (its own boundary terms left
    out) is what holds the boundary's velocity there, i.e. the boundary's force on
    the gas (the gas's on the boundary is minus that), as consistent as the solve itself and converging as fast as the
    solution does (a traction integral from the gradients loses an order). Meant for
    a body in the flow, or a boundary whose nodes it shares with no other group
    carrying a velocity: at a shared node the reactions of both are one number."""
    from fem_gas.solver import JIT_OPTIONS

    gm, V = gas.gas_mesh, gas.V
    form = fem.form(gas.momentum_residual(leave_out=name), jit_options=JIT_OPTIONS)
    fdim = gas.mesh.topology.dim - 1
    nodes = fem.locate_dofs_topological(V, fdim, gm.facet_tags.find(gm.tag(name)))
    nodes = nodes[nodes < V.dofmap.index_map.size_local]  # each node counted by its owner

    def force() -> np.ndarray:
        residual = fem.assemble_vector(form)
        residual.scatter_reverse(la.InsertMode.add)
        # the residual there is the boundary's force on the gas: the gas's on it is minus that
        return -gas.mesh.comm.allreduce(residual.array.reshape(-1, gas.dim)[nodes].sum(axis=0))

    return force


@dataclass
class LayerFlux:
    """The superficial gas flux through a layer of cells [m^3/s; m^2/s in 2D], as the
    discrete continuity equation counts it: `resolved`, that of the velocity
    unknown j, and `subscale`, that of equal order's stabilisation (its subscale
    velocity times eps; 0 for Taylor-Hood). Their sum is what the solve conserves."""

    resolved: float
    subscale: float

    @property
    def total(self) -> float:
        return self.resolved + self.subscale


def layer_flux(gas, point, normal) -> Callable[[], LayerFlux]:
    """The flux through the layer of cells that the plane through `point` with
    `normal` cuts: -int (j + eps u') . grad H, H the pressure-space function that is 1
    at the nodes on the plane's back side and 0 at the others. Testing the continuity
    equation with H gives it: at a steady state with the flow entering on the back
    side only through inlets and leaving on the front side, `total` equals the inflow
    to the solver's tolerance, through every layer (sources and d_t eps apart). A
    callable reading the current solution (all ranks)."""
    from fem_gas.forms import QUADRATURE_DEGREE

    d = gas.dim
    n = np.asarray(normal, dtype=float).reshape(d)
    if not np.linalg.norm(n) > 0:
        raise ValueError(f"plane normal {tuple(normal)} must not be zero")
    side = fem.Function(gas.Q)
    x = gas.Q.tabulate_dof_coordinates()[:, :d]
    side.x.array[:] = ((x - np.asarray(point, dtype=float).reshape(d)) @ n < 0).astype(float)
    dx = ufl.dx(domain=gas.mesh,
                metadata={"quadrature_degree": QUADRATURE_DEGREE[gas.discretisation]})
    resolved = fem.form(-ufl.dot(gas.j, ufl.grad(side)) * dx)
    subscale = None if gas.subscale is None else fem.form(
        -gas.eps * ufl.dot(gas.subscale, ufl.grad(side)) * dx)

    def flux() -> LayerFlux:
        total = [gas.mesh.comm.allreduce(fem.assemble_scalar(f)) if f is not None else 0.0
                 for f in (resolved, subscale)]
        return LayerFlux(*total)

    return flux


def gradient_fit(gas, up, low: float, high: float) -> Callable[[], float]:
    """-dp/dh, the slope of the pressure against the height h = x . up fitted by least
    squares over the pressure nodes with low < h < high (each rank's owned nodes, so
    serial and decomposed runs fit the same points) [Pa/m], as a callable reading the
    current solution. Over a bed, the local gradient Ergun's law describes; unlike the
    drop between two planes, every node of the band has its say. A ValueError where the
    band holds nodes at fewer than two heights."""
    from mpi4py import MPI

    owned = gas.Q.dofmap.index_map.size_local
    h = gas.Q.tabulate_dof_coordinates()[:owned, :gas.dim] @ np.asarray(up, float)[:gas.dim]
    band = np.flatnonzero((h > low) & (h < high))
    y = h[band] - 0.5 * (low + high)  # (centred: the normal equations lose no digits)
    comm = gas.mesh.comm
    n, sy, syy = comm.allreduce(np.array([len(y), y.sum(), y @ y]), op=MPI.SUM)
    if not n * syy - sy * sy > 1e-12 * (high - low) ** 2 * max(n, 1) ** 2:
        raise ValueError(f"no pressure nodes at two heights or more between {low:.4g} and "
                         f"{high:.4g} m to fit a gradient over: widen the band or refine the "
                         f"mesh")

    def slope() -> float:
        p = gas.p.x.array[band]
        n, sy, sp, syy, syp = comm.allreduce(np.array([len(p), y.sum(), p.sum(), y @ y, y @ p],
                                                      dtype=float), op=MPI.SUM)
        return float(-(n * syp - sy * sp) / (n * syy - sy * sy))

    return slope


def _located(mesh, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cell on this rank or -1, number of ranks holding it) for each point x (n, 3)."""
    from dolfinx import geometry
    from mpi4py import MPI

    tree = geometry.bb_tree(mesh, mesh.topology.dim)
    colliding = geometry.compute_colliding_cells(mesh, geometry.compute_collisions_points(tree, x), x)
    cells = np.array([colliding.links(k)[0] if len(colliding.links(k)) else -1
                      for k in range(len(x))], dtype=np.int32)
    return cells, mesh.comm.allreduce((cells >= 0).astype(np.int64), op=MPI.SUM)


def _padded(points, d: int) -> np.ndarray:
    """Points (n, d) as the (n, 3) array dolfinx takes (z = 0 in 2D)."""
    given = np.asarray(points, dtype=float).reshape(-1, d)
    x = np.zeros((len(given), 3))
    x[:, :d] = given
    return x


def point_probe(gas, points) -> Callable[[], tuple[np.ndarray, np.ndarray]]:
    """The gas velocity (n, d) and pressure (n,) at n points (n, d) of a d-dimensional
    mesh, as a callable that reads the current solution; the same answer on every
    rank whichever ranks hold the points (one found on several ranks, on a partition
    boundary, is their mean). Refuses points outside the gas mesh, naming the first."""
    from mpi4py import MPI

    d, mesh = gas.dim, gas.mesh
    x = _padded(points, d)
    cells, holders = _located(mesh, x)
    if (holders == 0).any():
        k = int(np.flatnonzero(holders == 0)[0])
        raise ValueError(f"probe point {x[k, :d].tolist()} lies outside the gas mesh")
    mine = np.flatnonzero(cells >= 0)

    def values() -> tuple[np.ndarray, np.ndarray]:
        out = np.zeros((len(x), d + 1))
        if len(mine):
            out[mine, :d] = gas.u.eval(x[mine], cells[mine]).reshape(-1, d)
            out[mine, d] = gas.p.eval(x[mine], cells[mine]).ravel()
        out = mesh.comm.allreduce(out, op=MPI.SUM) / holders[:, None]
        return out[:, :d], out[:, d]

    return values


@dataclass
class PlaneSample:
    """Over the section of the gas domain by a plane (a line in 2D): its area [m^2;
    m in 2D], the area means of p and u, and the superficial flux of gas through it,
    the integral of j.n, j = eps u [m^3/s; m^2/s in 2D]."""

    area: float
    pressure: float
    velocity: np.ndarray
    flux: float


def plane_probe(gas, point, normal, samples: int = 100) -> Callable[[], PlaneSample]:
    """The section of the gas domain by the plane through `point` with `normal`,
    sampled at the centres of a grid of samples x samples squares (2D: samples
    segments) over the domain's bounding box as seen in the plane; the squares whose
    centre lies in the mesh make up the section (exact for a plane across a box, to
    the grid's resolution at a curved wall). A callable that reads the current
    solution, the same on every rank."""
    from mpi4py import MPI

    d, mesh = gas.dim, gas.mesh
    n = np.asarray(normal, dtype=float).reshape(d)
    if not np.linalg.norm(n) > 0:
        raise ValueError(f"plane normal {tuple(normal)} must not be zero")
    n = n / np.linalg.norm(n)
    origin = np.asarray(point, dtype=float).reshape(d)
    tangents = np.linalg.svd(n[None, :])[2][1:]  # d - 1 unit vectors across n
    x = mesh.geometry.x[:, :d]
    # (arrays: MPI.MIN / MAX of the pickling allreduce compare them as wholes)
    lo = np.min(mesh.comm.allgather(x.min(axis=0, initial=np.inf)), axis=0)
    hi = np.max(mesh.comm.allgather(x.max(axis=0, initial=-np.inf)), axis=0)
    corners = np.array(np.meshgrid(*zip(lo, hi))).reshape(d, -1).T - origin
    reach = corners @ tangents.T  # the bounding box's corners in the plane's coordinates
    edges = [np.linspace(a, b, samples + 1) for a, b in zip(reach.min(axis=0), reach.max(axis=0))]
    centres = [0.5 * (e[1:] + e[:-1]) for e in edges]
    patch = np.prod([e[1] - e[0] for e in edges])
    grid = np.array(np.meshgrid(*centres, indexing="ij")).reshape(d - 1, -1).T
    xs = _padded(origin + grid @ tangents, d)
    cells, holders = _located(mesh, xs)
    inside = holders > 0
    mine = np.flatnonzero(cells >= 0)
    weight = patch / holders[mine]  # a point held by two ranks counts once
    area = patch * int(inside.sum())
    if area == 0.0:
        raise ValueError(f"the plane through {origin.tolist()} with normal {n.tolist()} "
                         f"does not cut the gas mesh")

    def sample() -> PlaneSample:
        def at(f, width):
            return f.eval(xs[mine], cells[mine]).reshape(-1, width) if len(mine) \
                else np.zeros((0, width))

        u, j, p = at(gas.u, d), at(gas.j, d), at(gas.p, 1).ravel()
        sums = mesh.comm.allreduce(np.concatenate([[weight @ p, weight @ (j @ n)],
                                                   weight @ u]), op=MPI.SUM)
        return PlaneSample(area, sums[0] / area, sums[2:] / area, sums[1])

    return sample
