"""Plug flow through a uniform packed bed, the reference of the coupled bed.

Reference: with eps and beta uniform, free-slip side walls and a uniform inflow U
(superficial), u = U/eps and eps dp/dy = -beta u + eps rho g_y exactly, so
dp/dy = -beta U / eps^2 + rho g_y. We take beta from Ergun's equation (void-fraction
form) for d = 4 mm, eps = 0.4, U = 0.4 m/s, so dp/dy is also Ergun's gradient plus
hydrostatics. Both discretisations, hexahedra and tetrahedra: 1e-6 relative (the
formulation is exact for this flow; what remains is the linear solver's round-off:
measured 1.3e-14 on the gradient, 5e-13 m/s on the velocity, checked at 1e-9 m/s).
"""

import numpy as np
import pytest

from fem_gas import GasProperties, GasSolver, Inlet, box_mesh

ETA, RHO, D, EPS, U = 1.8e-5, 1.2, 0.004, 0.4, 0.4


def ergun_gradient(eps, u_sup, d):
    return (150 * ETA * (1 - eps) ** 2 * u_sup / (eps ** 3 * d ** 2)
            + 1.75 * RHO * (1 - eps) * u_sup ** 2 / (eps ** 3 * d))


@pytest.mark.parametrize("discretisation", ["equal-order", "taylor-hood"])
@pytest.mark.parametrize("hexahedra", [True, False], ids=["hex", "tet"])
def test_uniform_bed_pressure_gradient(discretisation, hexahedra):
    beta = ergun_gradient(EPS, U, D) * EPS ** 2 / U
    gm = box_mesh(size=(0.102, 0.306, 0.102), cells=(3, 9, 3), hexahedra=hexahedra)
    s = GasSolver(gm, GasProperties(RHO, ETA), {"inlet": Inlet((0, U, 0)), "outlet": "outlet",
                                                "walls": "slip"},
                  discretisation=discretisation)
    s.set_fields(eps=EPS, beta=beta)
    s.solve_steady()
    y = s.Q.tabulate_dof_coordinates()[:, 1]
    slope = np.polyfit(y, s.p.x.array, 1)[0]
    expected = -ergun_gradient(EPS, U, D) - RHO * 9.81
    assert slope == pytest.approx(expected, rel=1e-6)
    assert np.allclose(s.u.x.array.reshape(-1, 3), (0, U / EPS, 0), atol=1e-9)


def test_pressure_level_without_outlet():
    """With velocities given on every boundary the pressure level is free: the solver
    pins it at one node, where set_pressure_reference puts the given value; the
    gradient is the plug-flow one as with an outlet."""
    from fem_gas import Velocity

    beta = 500.0
    gm = box_mesh(size=(0.1, 0.3, 0.1), cells=(2, 6, 2))
    plug = Velocity((0.0, U / EPS, 0.0))
    s = GasSolver(gm, GasProperties(RHO, ETA, gravity=(0, 0, 0)),
                  {"inlet": plug, "outlet": plug, "walls": "slip"})
    s.set_fields(eps=EPS, beta=beta)
    s.set_pressure_reference(7.0)
    s.solve_steady()
    X = s.Q.tabulate_dof_coordinates()
    at = np.argmin(np.linalg.norm(X - s.pressure_reference_point, axis=1))
    assert s.p.x.array[at] == pytest.approx(7.0, abs=1e-9)
    assert np.polyfit(X[:, 1], s.p.x.array, 1)[0] == pytest.approx(-beta * U / EPS ** 2, rel=1e-6)


def test_bad_fields_and_boundaries_are_refused():
    gm = box_mesh(size=(0.1, 0.3, 0.1), cells=(1, 2, 1))
    with pytest.raises(ValueError, match="no condition for boundary"):
        GasSolver(gm, GasProperties(), {"inlet": "inlet", "outlet": "outlet"})
    with pytest.raises(ValueError, match="does not have"):
        GasSolver(gm, GasProperties(), {"inlet": "inlet", "outlet": "outlet", "walls": "wall",
                                        "top": "wall"})
    with pytest.raises(ValueError, match="unknown condition"):
        GasSolver(gm, GasProperties(), {"inlet": "inlet", "outlet": "exit", "walls": "wall"})
    s = GasSolver(gm, GasProperties(), {"inlet": "inlet", "outlet": "outlet", "walls": "wall"})
    with pytest.raises(ValueError, match="eps must lie in"):
        s.set_fields(eps=1.5)
    with pytest.raises(ValueError, match="beta: give a number"):
        s.set_fields(beta=[1.0, 2.0])
    with pytest.raises(ValueError, match="viscosity"):
        GasProperties(viscosity=0.0)


#: A field split as a user would pass it (petsc_options): Schur complement, its
#: preconditioner from A00's lumped inverse, LU on both blocks.
SCHUR_SPLIT = {"ksp_type": "fgmres", "ksp_rtol": 1e-10, "ksp_max_it": 300,
               "pc_type": "fieldsplit", "pc_fieldsplit_type": "schur",
               "pc_fieldsplit_schur_fact_type": "full",
               "pc_fieldsplit_schur_precondition": "selfp",
               "mat_schur_complement_ainv_type": "lump",
               "fieldsplit_u_ksp_type": "preonly", "fieldsplit_u_pc_type": "lu",
               "fieldsplit_p_ksp_type": "preonly", "fieldsplit_p_pc_type": "lu",
               "ksp_error_if_not_converged": True}


@pytest.mark.parametrize("options", ["DIRECT", "LAGGED_LU", "ILU", "SCHUR_SPLIT"])
def test_every_solver_option_set_gives_the_plug_flow(options):
    """The shipped option sets, and a user's field split, on the nodal (equal-order)
    layout: each reaches the exact plug-flow gradient (the Krylov ones to rtol
    1e-8 or better, so 1e-6 on the slope). A field split's inner solvers get the
    options given for them, which PETSc reads only when the split creates them, at
    the first solve."""
    from fem_gas import solver_options

    opts = SCHUR_SPLIT if options == "SCHUR_SPLIT" else getattr(solver_options, options)
    beta = ergun_gradient(EPS, U, D) * EPS ** 2 / U
    gm = box_mesh(size=(0.102, 0.306, 0.102), cells=(3, 9, 3))
    s = GasSolver(gm, GasProperties(RHO, ETA), {"inlet": Inlet((0, U, 0)), "outlet": "outlet",
                                                "walls": "slip"}, petsc_options=opts)
    s.set_fields(eps=EPS, beta=beta)
    s.solve_steady()
    y = s.Q.tabulate_dof_coordinates()[:, 1]
    assert np.polyfit(y, s.p.x.array, 1)[0] == pytest.approx(
        -ergun_gradient(EPS, U, D) - RHO * 9.81, rel=1e-6)
    if options == "SCHUR_SPLIT":
        assert [k.getPC().getType() for k in s.ksp.getPC().getFieldSplitSubKSP()] == ["lu", "lu"]


@pytest.fixture(scope="module")
def plug_flow():
    beta = ergun_gradient(EPS, U, D) * EPS ** 2 / U
    gm = box_mesh(size=(0.102, 0.306, 0.102), cells=(3, 9, 3))
    s = GasSolver(gm, GasProperties(RHO, ETA), {"inlet": Inlet((0, U, 0)), "outlet": "outlet",
                                                "walls": "slip"})
    s.set_fields(eps=EPS, beta=beta)
    s.solve_steady()
    return s


def test_point_probe_reads_the_plug_flow(plug_flow):
    """The plug flow is in the discrete spaces, so a probe anywhere in the bed reads
    u = U/eps and the linear pressure exactly (to the solver's round-off, 1e-9);
    a point outside the mesh is refused."""
    from fem_gas.measures import point_probe

    s = plug_flow
    points = np.random.default_rng(3).uniform((0, 0, 0), (0.102, 0.306, 0.102), (20, 3))
    u, p = point_probe(s, points)()
    slope = -ergun_gradient(EPS, U, D) - RHO * 9.81
    assert np.allclose(u, (0, U / EPS, 0), atol=1e-9)
    assert np.allclose(p - p.mean(), slope * (points[:, 1] - points[:, 1].mean()), atol=1e-6)
    with pytest.raises(ValueError, match=r"probe point \[0.05, 0.4, 0.05\] lies outside"):
        point_probe(s, [[0.05, 0.4, 0.05]])


def test_plane_probe_measures_the_section(plug_flow):
    """Across the box the section is the box's cross-section (0.102^2 m^2), the flux
    eps u.n integrates to U times it, the mean pressure is the linear p at that
    height, all exact for the plug flow (round-off, checked at 1e-9). An oblique plane
    (normal (1, 1, 0)) cuts a 0.102 x 0.102 sqrt 2 section whose flux is still U x
    0.102^2 (mass conservation); its ends need not fall on the sampling grid's edges,
    so the bound is the grid's resolution, one sample in 100 (measured: exact)."""
    from fem_gas.measures import plane_probe, point_probe

    s, side = plug_flow, 0.102
    for y in (0.05, 0.2):
        cut = plane_probe(s, (0, y, 0), (0, 2, 0))()  # a normal need not be a unit vector
        assert cut.area == pytest.approx(side ** 2, rel=1e-9)
        assert cut.flux == pytest.approx(U * side ** 2, rel=1e-9)
        assert np.allclose(cut.velocity, (0, U / EPS, 0), atol=1e-9)
        assert cut.pressure == pytest.approx(point_probe(s, [(0.05, y, 0.05)])()[1][0], rel=1e-9)
    oblique = plane_probe(s, (0.05, 0.1, 0.05), (1, 1, 0))()
    assert oblique.area == pytest.approx(side ** 2 * np.sqrt(2), rel=1e-2)
    assert oblique.flux == pytest.approx(U * side ** 2, rel=1e-2)
    with pytest.raises(ValueError, match="does not cut the gas mesh"):
        plane_probe(s, (0, 0.5, 0), (0, 1, 0))


def test_gradient_fit_reads_the_plug_flows_gradient(plug_flow):
    """-dp/dh fitted over the pressure nodes of a band: the plug flow's pressure is
    linear in y, so the fit is its gradient, Ergun's plus the gas's weight, exact to the
    solve's round-off (bound 1e-9 relative), whatever the band; along -y the sign
    turns; a band without nodes at two heights cannot be fitted and is refused."""
    from fem_gas.measures import gradient_fit

    expected = ergun_gradient(EPS, U, D) + RHO * 9.81
    for low, high in ((0.0, 0.306), (0.05, 0.2), (0.1, 0.15)):
        assert gradient_fit(plug_flow, (0, 1, 0), low, high)() == pytest.approx(expected,
                                                                                rel=1e-9)
    assert gradient_fit(plug_flow, (0, -1, 0), -0.2, -0.05)() == pytest.approx(-expected,
                                                                               rel=1e-9)
    with pytest.raises(ValueError, match="no pressure nodes at two heights"):
        gradient_fit(plug_flow, (0, 1, 0), 0.101, 0.103)  # around one layer of nodes
