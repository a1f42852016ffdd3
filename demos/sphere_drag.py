# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

"""Stokes drag of a sphere in a spherical container: curved meshes, boundary forces, probes."""

# # The drag on a body: a sphere in a spherical container
#
# The gas solver as a CFD user meets it: a vessel with curved walls, meshed by
# gmsh with second-order tetrahedra, and the force of the flow on a named boundary.
#
# Run it with
#
# ```
# python demos/sphere_drag.py [--quick] [-o results/sphere_drag]
# mpiexec -n 2 python -m mpi4py demos/sphere_drag.py [--quick]
# ```
#
# `--quick` (a few seconds) solves one mesh with each discretisation; the full run
# refines it three times and writes the convergence of the drag to a JSON file.
#
# ## The problem
#
# A sphere of radius $a$ moves at $U$ through a still, viscous fluid held in a
# fixed spherical container of radius $b$, both centred at the origin, in creeping
# flow ($Re \ll 1$: no inertia). The drag has an exact closed form, Stokes' law
# times a wall factor (Cunningham 1910, Williams 1915; in Happel & Brenner, *Low
# Reynolds Number Hydrodynamics*, 1965):
#
# $$
# F = 6\pi\eta a U\,K(\lambda), \qquad
# K = \frac{1 - \lambda^5}{1 - \tfrac94\lambda + \tfrac52\lambda^3 - \tfrac94\lambda^5 + \lambda^6},
# \qquad \lambda = a/b .
# $$
#
# With $b = 2a$ the container raises the drag 7.29-fold: the wall is close, and a
# mesh that cuts the spheres' curvature with flat facets misses it by a few per cent.

# +
from __future__ import annotations

import argparse
import json
from pathlib import Path

import dolfinx_solver  # noqa: F401  (before dolfinx)
import gmsh
import numpy as np
from mpi4py import MPI

from fem_gas import GasProperties, GasSolver, Velocity
from fem_gas.measures import boundary_force, point_probe
from fem_gas.mesh_io import gmsh_session, mesh_from_gmsh_model

A, B = 0.01, 0.02           # sphere and container radii [m]
U, ETA = 1e-3, 1.8e-5       # the sphere's speed [m/s], the gas viscosity [Pa s]


def wall_factor(lam: float) -> float:
    return (1 - lam ** 5) / (1 - 2.25 * lam + 2.5 * lam ** 3 - 2.25 * lam ** 5 + lam ** 6)
# -

# ## The mesh: gmsh, curved
#
# The fluid is the shell between two spheres, built with gmsh's OpenCASCADE kernel
# and meshed with tetrahedra of size ~h. `setOrder(2)` puts each edge's midpoint on
# the true surface, so the cells follow the curvature. The two boundary groups are
# named by their size: the small one is the sphere. Every rank reads the mesh from
# rank 0 (`mesh_from_gmsh_model` distributes it).

# +
def spherical_shell(h: float, order: int = 2):
    """The gas between the sphere ('sphere') and the container ('container')."""
    with gmsh_session():
        if MPI.COMM_WORLD.rank == 0:
            gmsh.model.add("shell")
            shell, _ = gmsh.model.occ.cut([(3, gmsh.model.occ.addSphere(0, 0, 0, B))],
                                          [(3, gmsh.model.occ.addSphere(0, 0, 0, A))])
            gmsh.model.occ.synchronize()
            groups = {"sphere": [], "container": []}
            for dim, tag in gmsh.model.getBoundary(shell, oriented=False):
                x0, _, _, x1, _, _ = gmsh.model.getBoundingBox(dim, tag)
                groups["sphere" if x1 - x0 < A + B else "container"].append(tag)
            for name, tags in groups.items():
                gmsh.model.addPhysicalGroup(2, tags, name=name)
            gmsh.model.addPhysicalGroup(3, [shell[0][1]], name="gas")
            gmsh.option.setNumber("Mesh.MeshSizeMax", h)
            gmsh.model.mesh.generate(3)
            gmsh.model.mesh.setOrder(order)
        return mesh_from_gmsh_model()
# -

# ## The flow and its force on the sphere
#
# In the sphere's frame nothing changes in creeping flow but the boundary values:
# the sphere's surface moves at $U\hat y$, the container's is at rest. With a
# velocity on every boundary the pressure level is free, and the solver pins it.
# $\varepsilon = 1$ and $\beta = 0$: plain Stokes flow (`convection=False`).
#
# `boundary_force(gas, "sphere")` returns the force the gas exerts on the sphere,
# taken from the discrete momentum residual at the sphere's velocity unknowns:
# the force that holds the sphere's velocity there. It is consistent with the
# solve (the forces on the sphere and the container cancel, as the gas's momentum
# balance demands) and converges as fast as the solution does, where integrating
# the traction from the velocity's gradient would lose an order.
# `point_probe` reads u and p at any points: here on the axis, half-way between
# the spheres, where the fluid is dragged along at a fraction of U.

# +
def solve(h: float, discretisation: str, order: int = 2) -> dict:
    gas = GasSolver(spherical_shell(h, order), GasProperties(1.2, ETA, (0.0, 0.0, 0.0)),
                    {"sphere": Velocity((0.0, U, 0.0)), "container": Velocity((0.0, 0.0, 0.0))},
                    discretisation=discretisation, convection=False)
    gas.set_fields(eps=1.0, beta=0.0)
    gas.solve_steady()
    on_sphere, on_container = boundary_force(gas, "sphere")(), boundary_force(gas, "container")()
    u_axis, _ = point_probe(gas, [[0.0, 0.5 * (A + B), 0.0]])()
    drag = 6 * np.pi * ETA * A * U * wall_factor(A / B)
    return {"h": h, "discretisation": discretisation, "order": order,
            "drag_N": float(-on_sphere[1]), "reference_N": drag,
            "error": float(-on_sphere[1] / drag - 1), "balance": float(
                np.abs(on_sphere + on_container).max() / drag),
            "cross_stream": float(np.abs(on_sphere[[0, 2]]).max() / drag),
            "u_axis_over_U": float(u_axis[0, 1] / U)}
# -

# ## Run and check
#
# Each mesh is solved with Taylor–Hood (P2/P1) and equal order (P1/P1, PSPG);
# the full run adds finer meshes and one mesh of straight cells. The checks, on
# curved cells of a/3: Taylor–Hood within 1.5 % of the exact drag (measured
# +0.68 %; +1.2 % at a/2.5), equal order within 3 % (measured +0.04 %, but −4.6 %
# at a/2.5 and +1.1 % at 3 mm: its stabilisation's error does not shrink
# monotonically on these meshes); the two boundary forces cancel to 10⁻⁶ of the
# drag (measured 10⁻¹⁵: the gas's momentum balance, no body force, no inertia);
# the cross-stream force, zero by symmetry, below 0.5 % of the drag (measured
# 0.24 % for equal order on this unstructured mesh); and the fluid on the axis
# half-way out moves the sphere's way, slower than it (u/U = 0.29-0.34). Straight cells
# of a/3 miss the drag by −2.5 % with Taylor–Hood (full run).

# +
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="one mesh per discretisation")
    ap.add_argument("-o", "--output", type=Path, default=Path("results/sphere_drag"))
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    sizes = [A / 3] if args.quick else [A / 2.5, A / 3, A / 4]
    rows = [solve(h, d) for h in sizes for d in ("taylor-hood", "equal-order")]
    if not args.quick:
        rows.append(solve(A / 3, "taylor-hood", order=1))
    if comm.rank == 0:
        for r in rows:
            print(f"h = a/{A / r['h']:.1f}, {r['discretisation']:11s}, geometry order "
                  f"{r['order']}: drag {r['drag_N']:.4e} N against {r['reference_N']:.4e} "
                  f"({100 * r['error']:+.2f} %), u/U on the axis {r['u_axis_over_U']:.3f}")
    at = {(r["discretisation"], r["order"]): r for r in rows if r["h"] == A / 3}
    assert abs(at["taylor-hood", 2]["error"]) < 0.015
    assert abs(at["equal-order", 2]["error"]) < 0.03
    for r in rows:
        assert r["balance"] < 1e-6 and r["cross_stream"] < 5e-3
        assert 0 < r["u_axis_over_U"] < 1
    if comm.rank == 0:
        args.output.mkdir(parents=True, exist_ok=True)
        (args.output / "sphere_drag.json").write_text(json.dumps(rows, indent=1))
        print("checks passed")
        print("RESULT " + json.dumps({"rows": rows, "ranks": comm.size}))


if __name__ == "__main__":
    main()
# -
