"""UFL forms of the volume-averaged gas equations (see fem_gas.solver for the model).

The unknowns are the superficial velocity j = eps u and the pressure p. Where the gas
fraction jumps (a bed's top, a wall's looser packing) the interstitial velocity
u = j / eps of a plug flow is a rational function the elements cannot hold, while
j is constant: taking j as the unknown keeps a steady plug flow, and the mass flux
div j = -d_t eps, exact at any jump of eps (docs/theory/vans.md).

Two discretisations:
* "taylor-hood": P2/P1 (Q2/Q1), plain Galerkin — accurate, costly per cell;
* "equal-order": P1/P1 (Q1/Q1) with PSPG and SUPG — the residual-based
  stabilisation of Lethe's VANS solver and of Tezduyar's Navier-Stokes work. The
  stabilisation uses the strong momentum residual, with u = j / eps,
      R = rho d_t j + rho [(grad u) w + u div(w) / 2 - u d_t(eps) / 2]
          + eps grad p + beta u - F
  (w: the convecting superficial velocity; without its viscous part, which linear
  elements cannot represent), so it vanishes for any exact solution (consistent:
  plug flow through a uniform bed is reproduced exactly). Its weight is the
  interstitial velocity subscale u', whose superficial share eps u' carries the
  continuity equation's stabilising flux (the PSPG term (eps u', grad q); SUPG
  -(u', rho (grad v) w)), tracked in time at the quadrature points (the
  time-dependent subscales of Codina et al. 2007, in their linear form): a
  backward-Euler step of rho eps d_t(u') + u' / tau_s = -R,
      u' = tau (rho eps u'_n / dt - R),   tau = 1 / (rho eps / dt + 1 / tau_s),
      tau_s = [(2 rho |w| / h)^2 + (12 eps eta / h^2)^2 + beta^2]^(-1/2),
  which scales from Stokes to Darcy to convection. In a packed bed (Darcy) the
  stabilising flux eps u' is then -(eps^2 / beta) times the pressure gradient's
  residual: Darcy's own law. At a steady state u' = -tau_s R whatever dt: time
  stepping reaches the steady solve's answer. (A quasi-static u' = -tau R with dt
  inside tau, the common choice, makes the steady state depend on dt: 19-54 % of
  the peak velocity at 10 and 2 ms steps on a frozen bed.)
"""

from __future__ import annotations

from dataclasses import dataclass

import ufl

#: Degree 4 integrates the quadratic mass matrix exactly; UFL's own estimate for the
#: products with eps and w on hexahedra is far higher and makes assembly ~10x slower
#: for no change in the observed orders. Manufactured sources get more.
QUADRATURE_DEGREE = {"taylor-hood": 4, "equal-order": 2}
SOURCE_QUADRATURE_DEGREE = 8
DISCRETISATIONS = tuple(QUADRATURE_DEGREE)


@dataclass
class FormFields:
    """Everything the forms read: unknowns' spaces' test/trial functions come from
    the spaces of u and p; the rest are Functions and Constants the solver updates."""

    j_n: object          # superficial velocity at the last two levels
    j_nm1: object
    w: object            # convecting superficial velocity (extrapolated)
    eps: object
    eps_n: object
    eps_nm1: object
    beta: object
    solid_velocity: object
    body_force: object
    bdf: list            # c0, c1, c2: d_t(y) = c0 y + c1 y_n + c2 y_nm1
    convection: object   # 1 or 0
    gravity: object
    cell_size: object    # h: the cells' diameter (DG0, GasMesh.cell_diameter)
    density: float
    viscosity: float
    subscale: object = None       # u'_n at the quadrature points (equal order)
    subscale_rate: object = None  # 1 / dt of the subscale's step; 0 in a steady solve


def drag_measure(discretisation: str, domain=None):
    """The measure of the drag terms beta (u - v_s), u = j / eps: the cells' own
    quadrature, for both discretisations. A drag lumped at the vertices (beta_a j_a /
    eps_a, a diagonal matrix) makes each node's velocity answer the mean of the
    pressure gradients around it: at a bed's top, where the gradient falls from the
    bed's to nearly zero within a cell, the node below the top then carried half the
    flux (-26 % of j on 10 mm cells, +49 % above). The exchange (coupling.exchange)
    builds its deposits on this same measure, so that the gas feels exactly minus
    the particles' drag, sum K_p (u_p - v_p)."""
    return ufl.dx(domain=domain, metadata={"quadrature_degree": QUADRATURE_DEGREE[discretisation]})


def _dt_eps(f: FormFields):
    """d_t eps by the step's BDF formula (0 in a steady solve)."""
    c0, c1, c2 = f.bdf
    return c0 * f.eps + c1 * f.eps_n + c2 * f.eps_nm1


def _speed(f: FormFields):
    """|w| (superficial), kept away from 0 (its derivative at 0)."""
    return ufl.sqrt(ufl.dot(f.w, f.w) + 1e-30)


def interstitial(j, f: FormFields):
    """The interstitial velocity u = j / eps of a superficial velocity j."""
    return j / f.eps


def _momentum(j, f: FormFields):
    """(inertia, given): the momentum equation's terms acting on the superficial
    velocity j (drag and pressure apart) and its known terms."""
    rho, c0, c1, c2 = f.density, *f.bdf
    w, u = f.w, interstitial(j, f)
    # Convection in Temam's skew-symmetric form: the conservative d_t j + div(w u)
    # minus half of u (d_t eps + div w), which vanishes by continuity. The discrete
    # continuity residual is never exactly zero (PSPG, extrapolated w); without the
    # half it pumps kinetic energy in wherever eps varies sharply (one particle on
    # one node: the gas blew up within 0.2 s).
    dt_eps = _dt_eps(f)
    inertia = rho * c0 * j + rho * f.convection * (
        ufl.grad(u) * w + 0.5 * u * ufl.div(w) - 0.5 * dt_eps * u)
    given = (-rho * (c1 * f.j_n + c2 * f.j_nm1)
             + f.body_force + rho * f.eps * f.gravity)
    return inertia, given


def _strong_residual(j, f: FormFields):
    """(the strong momentum residual's part acting on j, its known part); the pressure
    term eps grad p and any manufactured source apart."""
    inertia, given = _momentum(j, f)
    return inertia + f.beta * interstitial(j, f), given + f.beta * f.solid_velocity


def _inverse_steady_tau(f: FormFields):
    """1 / tau_s (module docstring)."""
    rho, eps, h = f.density, f.eps, f.cell_size
    return ufl.sqrt((2 * rho * _speed(f) / h) ** 2
                    + (12 * eps * f.viscosity / h ** 2) ** 2 + f.beta ** 2)


def subscale_tau(f: FormFields):
    """tau of the subscale's step (module docstring): 1 / (rho eps / dt + 1 / tau_s)."""
    return 1.0 / (f.density * f.eps * f.subscale_rate + _inverse_steady_tau(f))


def subscale_memory(f: FormFields):
    """rho eps u'_n / dt: what the subscale's step knows (it enters as a known force)."""
    return f.density * f.eps * f.subscale_rate * f.subscale


def subscale_update(j, p, f: FormFields, momentum_source=None):
    """u' at the new level for the solution (j, p): tau (rho eps u'_n / dt - R)."""
    r_u, known = _strong_residual(j, f)
    residual = r_u + f.eps * ufl.grad(p) - known
    if momentum_source is not None:
        residual = residual - momentum_source
    return subscale_tau(f) * (subscale_memory(f) - residual)


def vans_forms(trial, test, f: FormFields, discretisation: str, momentum_source=None,
               mass_source=None, slip=(), weak_walls=(), outlets=()):
    """Block forms [[a_uu, a_up], [a_pu, a_pp]] and [L_u, L_p] for the trial functions
    (j, p) and test functions (v, q) of fem_gas.linear_system's layout. `slip` and
    `weak_walls` list (ds measure of a boundary, penalty) for free-slip walls and for
    no-slip walls imposed weakly; `outlets` (ds, traction vector or None)."""
    if discretisation not in DISCRETISATIONS:
        raise ValueError(f"discretisation must be one of {DISCRETISATIONS}, got "
                         f"{discretisation!r}")
    if discretisation == "equal-order" and f.subscale is None:
        raise ValueError("equal order needs FormFields.subscale and subscale_rate")
    rho, eta = f.density, f.viscosity
    (j, p), (v, q) = trial, test
    u = interstitial(j, f)
    mesh = f.eps.function_space.mesh
    eps, w = f.eps, f.w
    dx = ufl.dx(metadata={"quadrature_degree": QUADRATURE_DEGREE[discretisation]})
    dxs = ufl.dx(metadata={"quadrature_degree": SOURCE_QUADRATURE_DEGREE})
    tau_visc = lambda z: eta * (ufl.grad(z) + ufl.grad(z).T)  # noqa: E731

    # momentum: parts that act on j, on p, and what is known (drag kept apart)
    inertia, given = _momentum(j, f)
    dx_drag = drag_measure(discretisation)
    a_uu = ((ufl.inner(inertia, v) + eps * ufl.inner(tau_visc(u), ufl.grad(v))) * dx
            + ufl.inner(f.beta * u, v) * dx_drag)
    L_u = ufl.inner(given, v) * dx + ufl.inner(f.beta * f.solid_velocity, v) * dx_drag
    r_u, known = _strong_residual(j, f)  # for the stabilisation
    a_up = -p * ufl.div(eps * v) * dx
    a_pu = -q * ufl.div(j) * dx
    L_p = q * _dt_eps(f) * dx
    a_pp = None
    if momentum_source is not None:
        L_u += ufl.inner(momentum_source, v) * dxs
    if mass_source is not None:
        L_p += -q * mass_source * dxs

    h = f.cell_size
    if discretisation == "equal-order":
        tau = subscale_tau(f)
        known = known + subscale_memory(f)
        pspg = -eps * tau * ufl.grad(q)
        supg = tau * rho * f.convection * ufl.grad(v) * w
        r_p = eps * ufl.grad(p)
        # The viscous part of the strong residual is left out: linear elements cannot
        # represent it (their Laplacian vanishes cell by cell), and keeping the part
        # they can (Q1 cross derivatives, grad(eps).tau) changed the observed orders by
        # < 0.03 while making assembly dearer. This is the O(tau) inconsistency
        # tests/fem_gas/test_manufactured.py documents.
        a_uu += ufl.inner(r_u, supg) * dx
        # Grad-div (least squares on the continuity residual d_t eps + div j - m,
        # Tezduyar's LSIC), gamma = rho |w| h / 2: along a stream, equal order's
        # Galerkin continuity lets j alternate node to node with p taking up rho |w|
        # times the difference, a mode the momentum residual does not see. Convective
        # only: a viscous part (h^2 / 4 tau_s) locks P1 tetrahedra in creeping flow (a
        # sphere's Stokes drag +11 % instead of +1 %). Free of dt, as the steady state.
        gamma = 0.5 * rho * _speed(f) * h
        a_uu += gamma * ufl.div(j) * ufl.div(v) * dx
        L_u += -gamma * _dt_eps(f) * ufl.div(v) * dx
        if mass_source is not None:
            L_u += gamma * mass_source * ufl.div(v) * dxs
        a_up += ufl.inner(r_p, supg) * dx
        a_pu += ufl.inner(r_u, pspg) * dx
        a_pp = ufl.inner(r_p, pspg) * dx
        L_u += ufl.inner(known, supg) * dx
        L_p += ufl.inner(known, pspg) * dx
        if momentum_source is not None:
            L_u += ufl.inner(momentum_source, supg) * dxs
            L_p += ufl.inner(momentum_source, pspg) * dxs
    # Backflow stabilisation (Bazilevs et al. 2009) wherever the flux through the
    # boundary is not fixed strongly (outlets, Nitsche walls): gas entering there
    # would carry kinetic energy in unchecked (a slip-walled freeboard blew up at a
    # cell CFL of 1.5). The term takes it out and vanishes where w.n >= 0, so it is
    # consistent.
    n = ufl.FacetNormal(mesh)
    for ds in [d for d, _ in outlets] + [d for d, _ in slip] + [d for d, _ in weak_walls]:
        inflow = ufl.min_value(ufl.dot(w, n), 0.0)
        a_uu += -rho * f.convection * inflow * ufl.inner(u, v) * ds
    for ds, traction in outlets:
        if traction is not None:
            L_u += ufl.inner(traction, v) * ds
    # Free slip by Nitsche's method (j.n = 0, no tangential traction): the normal
    # traction terms that integration by parts leaves, their symmetric twins, and a
    # penalty eta/h; consistent, so any exact solution with j.n = 0 is kept exactly.
    # No-slip walls imposed weakly use the same terms for the whole vector (Bazilevs &
    # Hughes 2007): on a grid far coarser than the wall boundary layer (a packed bed's
    # Brinkman layer is ~0.4 mm) they act as a resolved wall would, where a strong
    # j = 0 on linear elements would block the whole first cell.
    if slip or weak_walls:
        normal = lambda z: ufl.dot(z, n) * n  # noqa: E731
        for ds, penalty, part in ([(d, pen, normal) for d, pen in slip]
                                  + [(d, pen, lambda z: z) for d, pen in weak_walls]):
            traction = lambda z: eps * tau_visc(z) * n  # noqa: E731
            a_uu += (-ufl.inner(traction(u), part(v)) - ufl.inner(traction(v), part(u))
                     + penalty * eta / h * ufl.inner(part(j), part(v))) * ds
            a_up += eps * p * ufl.dot(v, n) * ds
            a_pu += q * ufl.dot(j, n) * ds
    return [[a_uu, a_up], [a_pu, a_pp]], [L_u, L_p]
