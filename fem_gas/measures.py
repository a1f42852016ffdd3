"""Integral measures of a gas solution over all ranks."""

from __future__ import annotations

from typing import Callable

import dolfinx_solver  # noqa: F401  (before dolfinx)
import ufl
from dolfinx import fem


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
