"""Time accuracy and mass balance of the gas solver."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from mpi4py import MPI

from fem_gas import GasProperties, GasSolver, Inlet, box_mesh
from fem_gas.manufactured import manufactured_solver, unit_cube


def test_bdf2_is_second_order():
    """The time-dependent manufactured solution (fem_gas.manufactured, amplitude
    (1 + t/2)^2) on one mesh, integrated to T = 0.4 with dt = 0.1, 0.05, 0.025 and
    compared with dt = 0.00625 on the same mesh, which removes the spatial error:
    BDF2 (BDF1 first step, extrapolated convection) must show order 2 +- 0.15
    (measured 1.96 and 2.07 on the two pairs: the BDF1 start and the reference's own
    error shift them by a few hundredths)."""
    gm = unit_cube(2, True)
    finals = []
    for dt in (0.1, 0.05, 0.025, 0.00625):
        s, u_exact, _, t = manufactured_solver(gm, "taylor-hood", time_dependent=True)
        s.set_initial_velocity(u_exact)  # t = 0
        for _ in range(int(round(0.4 / dt))):
            t.value = s.time + dt
            s.step(dt)
        finals.append(s.u.x.array.copy())
    err = [np.linalg.norm(f - finals[-1]) for f in finals[:-1]]
    orders = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    print("\ntime errors", err, "orders", orders)
    assert orders[-1] == pytest.approx(2.0, abs=0.15)


@pytest.mark.parametrize("discretisation", ["equal-order", "taylor-hood"])
def test_mass_balance_with_changing_eps(discretisation):
    """Net outflow of eps u through the boundary equals -int d(eps)/dt (the BDF
    difference the solver uses), to solver round-off (1e-10 of the inflow; measured
    9e-15), while eps changes in space and time and the walls are no-slip (the
    storage term is 0.78 of the inflow: checked above 1e-3)."""
    gm = box_mesh(size=(0.1, 0.3, 0.1), cells=(3, 9, 3))
    s = GasSolver(gm, GasProperties(), {"inlet": Inlet((0, 0.5, 0)), "outlet": "outlet",
                                        "walls": "wall"}, discretisation=discretisation)
    mesh = gm.mesh
    x = ufl.SpatialCoordinate(mesh)
    total = lambda form: mesh.comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM)  # noqa: E731
    dx = ufl.dx(metadata={"quadrature_degree": 8})
    ds = ufl.ds(domain=mesh, metadata={"quadrature_degree": 8})
    n = ufl.FacetNormal(mesh)
    dt = 0.01
    history = []
    for k in range(4):
        phase = 2 * np.pi * 5 * (k + 1) * dt
        s.set_fields(eps=0.7 + 0.2 * np.sin(phase) * ufl.sin(ufl.pi * x[1] / 0.3), beta=5.0)
        history.append(s.eps.x.array.copy())
        s.step(dt)
    # the last step was BDF2: d_t eps = (3 e^{n+1} - 4 e^n + e^{n-1}) / (2 dt)
    d_eps = fem.Function(s.E)
    d_eps.x.array[:] = (3 * history[-1] - 4 * history[-2] + history[-3]) / (2 * dt)
    outflow = total(ufl.dot(s.eps * s.u, n) * ds)
    inflow = 0.5 * 0.1 * 0.1
    assert abs(outflow + total(d_eps * dx)) < 1e-10 * inflow
    assert abs(total(d_eps * dx)) > 1e-3 * inflow  # eps really changed
