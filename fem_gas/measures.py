"""Integral measures of a gas solution over all ranks: boundary means, boundary forces."""

from __future__ import annotations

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


def point_probe(gas, points) -> Callable[[], tuple[np.ndarray, np.ndarray]]:
    """The gas velocity (n, d) and pressure (n,) at n points (n, d) of a d-dimensional
    mesh, as a callable that reads the current solution; the same answer on every rank whichever ranks hold the
    points (one found on several ranks, on a partition boundary, is their mean).
    Refuses points outside the gas mesh, naming the first."""
    from dolfinx import geometry
    from mpi4py import MPI

    d = gas.dim
    given = np.asarray(points, dtype=float).reshape(-1, d)
    x = np.zeros((len(given), 3))  # dolfinx takes 3D points (z = 0 in 2D)
    x[:, :d] = given
    mesh = gas.mesh
    tree = geometry.bb_tree(mesh, mesh.topology.dim)
    colliding = geometry.compute_colliding_cells(mesh, geometry.compute_collisions_points(tree, x), x)
    found = np.array([len(colliding.links(k)) > 0 for k in range(len(x))])
    cells = np.array([colliding.links(k)[0] if f else -1 for k, f in enumerate(found)], np.int32)
    holders = mesh.comm.allreduce(found.astype(np.int64), op=MPI.SUM)
    if (holders == 0).any():
        k = int(np.flatnonzero(holders == 0)[0])
        raise ValueError(f"probe point {given[k].tolist()} lies outside the gas mesh")
    mine = np.flatnonzero(found)

    def values() -> tuple[np.ndarray, np.ndarray]:
        out = np.zeros((len(x), d + 1))
        if len(mine):
            out[mine, :d] = gas.u.eval(x[mine], cells[mine]).reshape(-1, d)
            out[mine, d] = gas.p.eval(x[mine], cells[mine]).ravel()
        out = mesh.comm.allreduce(out, op=MPI.SUM) / holders[:, None]
        return out[:, :d], out[:, d]

    return values
