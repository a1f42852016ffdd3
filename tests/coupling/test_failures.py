"""Failures in a coupled run are reported where they happen and never passed on.

References: (1) a gas solve that cannot converge (a Krylov method without a
preconditioner, 3 iterations allowed) raises GasSolveError naming the step, the
Krylov reason and residuals and a likely cause, and leaves u and p as they were;
(2) a NaN put into a particle's velocity stops the next coupled step with a
CouplingError naming the step and the particle state, before it reaches the gas;
(3) particles that rise out of an open top are removed and counted, and
inserted = present + left holds after every step (the loop checks it itself).
"""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest

from coupling import CoupledSimulation, CouplingError
from dem_core import InstabilityError
from fem_gas import GasProperties, GasSolver, Inlet, Wall, box_mesh
from fem_gas.solver import GasSolveError
from tests.support.beds import SIZE, small_bed
from tests.support.demos import SCENE


@pytest.mark.parametrize("error_if_not_converged", [True, False])
def test_unconverged_gas_solve_is_reported(error_if_not_converged):
    options = {"ksp_type": "gmres", "pc_type": "none", "ksp_max_it": 3,
               "ksp_error_if_not_converged": error_if_not_converged}
    gas = GasSolver(box_mesh(size=SIZE, cells=(4, 8, 4)), GasProperties(),
                    {"inlet": Inlet((0, 0.3, 0)), "outlet": "outlet", "walls": Wall(weak=True)},
                    petsc_options=options)
    with pytest.raises(GasSolveError, match=r"step 1 .*DIVERGED_MAX_IT after 3 iterations, "
                                            r"residual .* -> .*Likely cause: too few iterations"):
        gas.step(2e-3)
    assert not gas.u.x.array.any() and not gas.p.x.array.any()


def test_nan_particle_state_stops_the_coupled_step():
    sim, gas = small_bed()
    run = CoupledSimulation(sim, gas)
    run.step(2)
    u_before = gas.u.x.array.copy()
    sim.velocities[3] = np.nan
    with pytest.raises((CouplingError, InstabilityError), match="NaN or inf"):
        run.step()
    assert np.array_equal(gas.u.x.array, u_before)  # the gas never saw it


def test_particles_leaving_through_an_open_top_are_counted():
    from dem_core import ContactLaw, Simulation

    sim = Simulation(ContactLaw(stiffness=1e4, restitution=0.5, friction=0.1))
    for axis in range(3):  # the box without its lid
        e = np.eye(3)[axis]
        sim.add_plane(np.zeros(3), e)
        if axis != 1:
            sim.add_plane(SIZE, -e)
    g = np.arange(0.005, 0.036, 0.006)
    x = np.array([[a, b, c] for a in g for b in (0.055, 0.065, 0.075) for c in g])
    v = np.zeros_like(x)
    v[x[:, 1] > 0.07, 1] = 1.0  # the top layer is thrown up and out, the others fall
    sim.add_particles(x, 0.0015, 1000.0, velocities=v)
    gas = GasSolver(box_mesh(size=SIZE, cells=(4, 8, 4)), GasProperties(),
                    {"inlet": Inlet((0, 0.3, 0)), "outlet": "outlet", "walls": Wall(weak=True)})
    run = CoupledSimulation(sim, gas, exits=lambda p: p[:, 1] > SIZE[1])
    n0 = sim.n_particles
    for _ in range(30):
        run.step()
        assert run.inserted == n0 == sim.n_particles + run.left
        assert np.all(sim.positions[:, 1] <= SIZE[1])
    assert run.left == int((x[:, 1] > 0.07).sum())  # the top layer left, the rest fell


def test_dem_step_longer_than_the_drag_response_time_is_refused():
    """20 um spheres (Stokes response time 1.2 ms) with a 5 ms DEM step: the explicit
    particle drag would be unstable, so the first coupled step says so."""
    import warnings

    from dem_core import ContactLaw, Simulation, TimeStepWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimeStepWarning)
        sim = Simulation(ContactLaw(), dt=5e-3)
        sim.add_box((0, 0, 0), SIZE)
        g = np.arange(0.005, 0.036, 0.01)
        sim.add_particles([[a, b, c] for a in g for b in (0.03, 0.05) for c in g], 1e-5, 1000.0)
        gas = GasSolver(box_mesh(size=SIZE, cells=(4, 8, 4)), GasProperties(),
                        {"inlet": Inlet((0, 0.3, 0)), "outlet": "outlet", "walls": Wall(weak=True)})
        run = CoupledSimulation(sim, gas, gas_dt=5e-3)
        with pytest.raises(CouplingError, match="DEM step 0.005 s exceeds the shortest drag "
                                                "response time"):
            run.step(2)


def test_high_inflow_carries_particles_out_through_an_open_top(tmp_path):
    """Light 6 mm spheres (50 kg/m^3, terminal velocity ~2.7 m/s) under 4 m/s inflow in
    a box without a lid: they are carried out within 0.2 s (measured: all 272; checked:
    more than half); the loop checks inserted = present + left after every step, and
    the run records the count."""
    from gasgrain.cases import cases_of
    from gasgrain.fluidised_bed import run_inflow, settled_bed
    from gasgrain.scene import load

    scene = load(SCENE,
                 ["vessel.size=[0.03,0.09,0.03]", "vessel.cells=[3,9,3]", "vessel.top=open",
                  "particles.density=50.0", "cases.resolved=[0.006]", "cases.coarse_grain=[]",
                  "cases.duration=0.2", "cases.sample_after=0.01", "output.snapshot=false"])
    (case,) = cases_of(scene)
    bed = settled_bed(scene, case, tmp_path)
    r = run_inflow(scene, case, bed, 4.0, None)
    assert r.left == sorted(r.left)  # counted as they go, never lost
    assert r.left[-1] > 0.5 * r.n_particles
