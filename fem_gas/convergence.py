"""Mesh-convergence studies: errors on a mesh sequence, observed orders, a table and
a log-log plot. A user supplies the meshes and a function that solves on one mesh and
returns its errors; errors_against() measures L2/H1 errors against exact fields."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fem_gas.mesh_io import GasMesh

ERROR_QUADRATURE_DEGREE = 8


@dataclass
class ConvergenceStudy:
    """Errors per mesh and the orders between meshes; h is the mean cell size
    (volume / cells)^(1/3), which is steadier than the largest diameter on
    unstructured meshes."""

    h: list = field(default_factory=list)
    dofs: list = field(default_factory=list)
    errors: dict = field(default_factory=dict)

    def add(self, h: float, dofs: int, errors: dict) -> None:
        self.h.append(h)
        self.dofs.append(dofs)
        for name, e in errors.items():
            self.errors.setdefault(name, []).append(e)

    def orders(self, name: str) -> np.ndarray:
        h, e = np.array(self.h), np.array(self.errors[name])
        return np.log(e[1:] / e[:-1]) / np.log(h[1:] / h[:-1])

    def table(self) -> str:
        names = list(self.errors)
        head = f"{'h':>10} {'dofs':>8} " + " ".join(f"{n:>12} {'order':>6}" for n in names)
        rows = [head]
        for i, (h, n) in enumerate(zip(self.h, self.dofs)):
            cells = []
            for name in names:
                order = f"{self.orders(name)[i - 1]:6.2f}" if i else " " * 6
                cells.append(f"{self.errors[name][i]:12.4e} {order}")
            rows.append(f"{h:10.4g} {n:8d} " + " ".join(cells))
        return "\n".join(rows)

    def plot(self, path: str | Path, title: str = "") -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.5, 4.2))
        for name, e in self.errors.items():
            ax.loglog(self.h, e, "o-", label=f"{name} (last order {self.orders(name)[-1]:.2f})")
        ax.set_xlabel("h = (volume / cells)^(1/3)")
        ax.set_ylabel("error")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)


def run_study(meshes: Iterable[GasMesh], solve: Callable[[GasMesh], tuple[int, dict]]
              ) -> ConvergenceStudy:
    """solve(mesh) -> (number of unknowns, {error name: value}) for each mesh."""
    study = ConvergenceStudy()
    for gm in meshes:
        dofs, errors = solve(gm)
        study.add(mesh_size(gm), dofs, errors)
    return study


def mesh_size(gm: GasMesh) -> float:
    mesh = gm.mesh
    tdim = mesh.topology.dim
    volume = mesh.comm.allreduce(fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=mesh))),
                                 op=MPI.SUM)
    return (volume / mesh.topology.index_map(tdim).size_global) ** (1.0 / tdim)


def errors_against(u_h: fem.Function, p_h: fem.Function, u_exact, p_exact) -> dict:
    """L2 and H1-seminorm errors of u, L2 error of p with both means removed (the
    pressure level is a convention), for exact fields given as UFL expressions."""
    mesh = u_h.function_space.mesh
    dx = ufl.dx(domain=mesh, metadata={"quadrature_degree": ERROR_QUADRATURE_DEGREE})
    total = lambda form: mesh.comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM)  # noqa: E731
    vol = total(1.0 * dx)
    p_shift = (total(p_h * dx) - total(p_exact * dx)) / vol
    eu, ep = u_h - u_exact, p_h - p_exact - p_shift
    return {"u L2": np.sqrt(total(ufl.inner(eu, eu) * dx)),
            "u H1": np.sqrt(total(ufl.inner(ufl.grad(eu), ufl.grad(eu)) * dx)),
            "p L2": np.sqrt(total(ep * ep * dx))}
