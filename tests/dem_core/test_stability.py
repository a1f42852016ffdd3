"""The stability monitor stops a DEM run that is going unstable, before NaN/inf.

Reference: energy. 150 spheres of 6 mm (Table 1's contact law) drop from a lattice
onto the floor of a closed box: a dissipative system, whose mechanical energy
(kinetic + potential + springs) can only fall. At dt = t_c/20 it does (and the
monitor stays quiet over 20,000 steps); at dt = t_c/1.2, beyond velocity Verlet's
limit (omega dt < 2, dt < t_c/1.57 for one spring), the unmonitored run gains energy
out of nothing, while the monitored run stops within the first impacts, with finite
positions and a message that names the step, the particle and the fix. The sweep in
benchmarks/dt_stability.py finds the largest stable dt on the rain-filled bed.
Measured: at t_c/20 the energy falls by 9 % and the largest overlap is 1.1e-4 of a
diameter (checked: below 1 %, far under the monitor's 25 %); at t_c/1.2 the
unmonitored energy grows 13,000-fold within 2,000 steps (checked: by more than 1 %)
and the monitor stops the run at step 92 (checked: before step 2,000); the settling
bed at t_c/3 overlaps by 1.3 % at most (checked: below 5 %).
"""

import warnings

import numpy as np
import pytest

from dem_core import ContactLaw, InstabilityError, Simulation, TimeStepWarning


def dropped_lattice(dt_fraction: float, overlap_limit: float) -> Simulation:
    law = ContactLaw(stiffness=1e4, restitution=0.5, friction=0.1)
    mass = 1000.0 * np.pi / 6.0 * 0.006 ** 3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimeStepWarning)
        sim = Simulation(law, dt=law.contact_time(0.5 * mass) / dt_fraction,
                         overlap_limit=overlap_limit)
    sim.add_box((0, 0, 0), (0.04, 0.2, 0.04))
    g = 0.005 + 0.0065 * np.arange(5)
    x = np.array([[a, 0.0035 + 0.0065 * k, c] for a in g for c in g for k in range(6)])
    sim.add_particles(x, 0.003, 1000.0)
    return sim


def energy(sim: Simulation) -> float:
    return sim.kinetic_energy() + sim.potential_energy() + sim.contact_energy()


def test_stable_step_loses_energy_and_monitor_stays_quiet():
    sim = dropped_lattice(20.0, 0.25)
    e0 = energy(sim)
    sim.step(20000)
    assert energy(sim) < e0
    assert sim.largest_overlap()[0] < 0.01


def test_unstable_step_is_stopped_before_nan():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimeStepWarning)
        free = dropped_lattice(1.2, 0.0)   # monitor off: the control
        e0 = energy(free)
        free.step(2000)
        assert energy(free) > e0 + 0.01 * abs(e0)  # energy from nowhere: unstable

        sim = dropped_lattice(1.2, 0.25)
        with pytest.raises(InstabilityError, match=r"t_c/1.2.*use dt <= t_c/20") as err:
            sim.step(20000)
    assert sim.steps < 2000
    assert "particle id" in str(err.value) and f"step {sim.steps}" in str(err.value)
    assert np.isfinite(sim.positions).all() and np.isfinite(sim.velocities).all()


def test_energy_monitor_stops_an_unstable_run_the_overlap_limit_lets_through():
    """The second monitor: with the overlap limit off, run() still stops the
    t_c/1.2 run on its energy gain (fixed walls, dissipating contacts), and leaves the
    t_c/20 run alone."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimeStepWarning)
        sim = dropped_lattice(1.2, 0.0)
        with pytest.raises(InstabilityError, match="mechanical energy rose"):
            sim.run(2000 * sim.dt, every=100)
    assert np.isfinite(sim.positions).all()
    calm = dropped_lattice(20.0, 0.0)
    calm.run(20000 * calm.dt, every=100)


def test_overlap_limit_is_checked():
    with pytest.raises(ValueError, match="overlap_limit"):
        Simulation(overlap_limit=1.5)


def test_largest_stable_step_of_the_settling_bed():
    """The sweep of benchmarks/dt_stability.py at its edge: the rain-filled 6 mm bed
    settles at t_c/3 and is stopped by the monitor, with finite positions, at t_c/2.
    This is the limit scenes enforce (gasgrain.scene.DT_FRACTION_MIN)."""
    from benchmarks.dt_stability import settle
    from gasgrain.scene import DT_FRACTION_MIN

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimeStepWarning)
        edge, beyond = settle(DT_FRACTION_MIN), settle(2.0)
    assert edge["stable"] and edge["largest_overlap"] < 0.05
    assert beyond["outcome"].startswith("stopped") and beyond["positions_finite"]
