"""The gas of a bed scene: its solver on the vessel's mesh with a condition per
boundary group, its step capped for stability, and its coupling to the particles."""

from __future__ import annotations

from typing import Callable

import numpy as np

from gasgrain.bed.fill import density_of

def schedule_value(value, t: float) -> float:
    """A number, or the piecewise-linear [[t, v], ...] at t (held beyond its ends)."""
    if not isinstance(value, list):
        return float(value)
    times, values = zip(*value)
    return float(np.interp(t, times, values))


def response_times(gas, kinds: list[tuple[float, float, float]], void: float) -> list[float]:
    """The drag response time [s] of each of the particles' `kinds` ((diameter, fine
    diameter, density)) at its Ergun/Eq. 34 lift-off in a bed of void fraction `void`."""
    from coupling.policy import response_time
    from gasgrain.correlations import ergun_liftoff_velocity

    return [response_time(gas.drag, d, d_f, rho_p, void, ergun_liftoff_velocity(
        void, d_f, rho_p, gas.density, gas.viscosity) / void, gas.density, gas.viscosity)
        for d, d_f, rho_p in kinds]


def step_and_hold(gas, kinds: list[tuple[float, float, float]], void: float
                  ) -> tuple[float, bool]:
    """gas.gas_dt capped at half the shortest drag response time of the particles'
    `kinds` ((diameter, fine diameter, density) of the smallest of each: a coarse
    grain's drag is its fine particles', Eq. 25, 28) at their Ergun lift-off in the
    settled bed (void fraction `void`): the coupling's stability limit
    (coupling.policy); and whether the gas forces are held over it (hold_forces "auto":
    where that is stable)."""
    from coupling.policy import can_hold_forces, stable_gas_dt

    taus = response_times(gas, kinds, void)
    gas_dt = stable_gas_dt(gas.gas_dt, min(taus))
    hold = can_hold_forces(gas_dt, min(taus)) if gas.hold_forces == "auto" else gas.hold_forces
    return gas_dt, hold


def inlet_direction(geometry, b) -> np.ndarray:
    """The unit vector inlet b's gas enters along (its direction, or the inward
    normal); a SceneError where it does not point into the vessel."""
    from gasgrain.scene_schema import SceneError

    inward = -geometry.plane(b.group)[1]
    if not b.direction:
        return inward
    d = np.asarray(b.direction, float) / np.linalg.norm(b.direction)
    if d @ inward < 1e-3:
        raise SceneError(f"boundary {b.group!r}: direction = {b.direction} does not point into "
                         f"the vessel (the inward normal is {np.round(inward, 6).tolist()}); "
                         f"give a direction within 90 degrees of it, or [] for the normal")
    return d


def inlet_profile(geometry, group: str, degree: int) -> Callable[[np.ndarray], np.ndarray]:
    """The parabolic profile's factor at points x (3, n): 1 - (r/R)^2 about the group's
    centroid within its plane (R: its farthest vertex; 0 beyond), divided by the mean
    over the group of its interpolant in the velocity space of that degree (the vertex
    rule for degree 1, the edge midpoints for 2: each exact for its interpolant), so
    that the gas enters at the mean velocity given whatever the inlet's cells."""
    centre, normal, area = geometry.plane(group)
    tris = geometry.points[geometry.groups[group]]

    def radial(x):  # (n, 3) -> r^2 within the plane
        v = x - centre
        return np.einsum("ij,ij->i", v, v) - (v @ normal) ** 2

    r2_max = float(radial(geometry.points[np.unique(geometry.groups[group])]).max())
    nodes = tris if degree == 1 else 0.5 * (tris + np.roll(tris, -1, axis=1))
    tri_area = geometry.triangle_areas(group)
    f_nodes = 1.0 - radial(nodes.reshape(-1, 3)).reshape(-1, 3) / r2_max
    mean = float((tri_area * f_nodes.mean(axis=1)).sum() / area)
    return lambda x: np.maximum(1.0 - radial(x.T) / r2_max, 0.0) / mean


def conditions(scene, geometry, mesh, clock: Callable[[], float]) -> dict:
    """A gas condition per boundary group. Inlets: their velocity schedule at the run's
    time clock() along their direction (the inward normal by default), uniform or with
    a parabolic profile (inlet_profile). Outlets: where they all lie at one height,
    p = 0 on them; else the quiescent gas's pressure, p = rho_g g.x (zero at the
    origin's height; traction -p n, exact where eps = 1), so that outlets at different
    heights (a hopper's orifice and its top) drive no flow of their own."""
    import ufl

    from fem_gas import Inlet, Outlet, Slip, Wall

    up = -np.asarray(scene.vessel.gravity, float) / np.linalg.norm(scene.vessel.gravity)
    heights = np.concatenate([geometry.points[np.unique(geometry.groups[b.group])] @ up
                              for b in scene.boundaries if b.gas == "outlet"] or [[0.0]])
    level = float(np.ptp(heights)) <= 1e-9 * float(np.ptp(geometry.points @ up))
    outlet = Outlet() if level else Outlet(traction=-scene.gas.density * ufl.dot(
        ufl.as_vector(scene.vessel.gravity), ufl.SpatialCoordinate(mesh)) * ufl.FacetNormal(mesh))
    out, degree = {}, 2 if scene.gas.discretisation == "taylor-hood" else 1
    for b in scene.boundaries:
        if b.gas == "inlet":
            shape = (inlet_profile(geometry, b.group, degree) if b.profile == "parabolic"
                     else lambda x: np.ones(x.shape[1]))
            out[b.group] = Inlet(lambda x, b=b, n=inlet_direction(geometry, b), f=shape: np.outer(
                n * schedule_value(b.velocity, clock()), f(x)))
        else:
            out[b.group] = {"outlet": outlet, "wall": Wall(weak=True),
                            "slip": Slip()}[b.gas]
    return out


def coupled_gas(run, clock: Callable[[], float], restart: dict | None = None,
                fields: dict | None = None):
    """(the CoupledSimulation of run's particles and gas, whether forces are held);
    restart: a checkpoint's state, put into run.sim (which holds walls only); fields:
    with it, the gas's fields gathered on another partition (a repartitioned run,
    gasgrain.bed.rebalance), restart then holding the particles' state only."""
    from coupling import CoupledSimulation
    from fem_gas import GasProperties, GasSolver
    from fem_gas.solver_options import solver_options

    s, g, sim = run.scene, run.scene.gas, run.sim
    p = run.particles
    smallest = {int(k): float(p.d[p.species == k].min()) for k in np.unique(p.species)}
    gas_dt, hold = step_and_hold(g, [(d, d / s.species[k].coarse_grain, density_of(s, k))
                                     for k, d in smallest.items()], run.bed_void)
    sim.enable_gas(g.drag, g.density, g.viscosity, g.pressure_gradient_force, hold)
    scale = np.array([sp.coarse_grain for sp in s.species])
    sim.drag_scale[:] = scale[run.particles.species[sim.ids]]  # Eq. 25, 28: drag x s^3
    solver, options = solver_options(g.solver, g.discretisation, g.petsc_options)
    gas = GasSolver(run.gas_mesh, GasProperties(g.density, g.viscosity, tuple(s.vessel.gravity)),
                    conditions(s, run.geometry, run.gas_mesh.mesh, clock),
                    discretisation=g.discretisation, field_degree=1, petsc_options=options,
                    refactor_every=g.refactor_every if solver == "lagged_lu" else 1)
    if fields is not None:
        from fem_gas.transfer import restore

        restore(gas.state_functions(), fields, run.gas_mesh.smallest_edge())
        gas.time, gas.steps = float(restart["gas_clock"][0]), int(restart["gas_clock"][1])
        restart = {**restart, **gas.capture_state()}
    coupled = CoupledSimulation(sim, gas, gas_dt=gas_dt,
                                filter_length=g.smoothing_length(float(run.particles.d.max())),
                                exits=run.outlets, restart=restart)
    return coupled, hold
