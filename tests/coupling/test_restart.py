"""Checkpoint and restart of a coupled run continue it bit for bit.

Reference: the uninterrupted run itself. A small frictional bed falls into a weak
upflow (the coupled loop's test scene); its state is captured after 40 gas steps
(contacts with history by then), written to an .npz and read back into a new
simulation and a new gas solver (walls only), and both runs go on for 15 more gas
steps: positions, velocities, spins and the gas's u and p must be identical
(np.array_equal, not a tolerance). A control restart that recomputes the forces
instead of restoring them departs from it, so the comparison can fail.
"""

import dolfinx_solver  # noqa: F401
import numpy as np

from coupling import CoupledSimulation
from dem_core import ContactLaw, Simulation
from tests.support.beds import SIZE, small_bed


def walls_only():
    sim = Simulation(ContactLaw(stiffness=1e4, restitution=0.5, friction=0.1))
    sim.add_box((0, 0, 0), SIZE)
    return sim


def final_state(run):
    s = run.sim
    return [s.positions.copy(), s.velocities.copy(), s.angular_velocities.copy(),
            run.gas.u.x.array.copy(), run.gas.p.x.array.copy()]


def test_restart_is_bit_for_bit(tmp_path):
    sim, gas = small_bed()
    run = CoupledSimulation(sim, gas)
    run.step(40)
    assert len(sim.contact_history().pair_ids) > 50  # springs to carry over
    np.savez(tmp_path / "state.npz", **run.capture_state())
    run.step(15)
    reference = final_state(run)

    state = dict(np.load(tmp_path / "state.npz"))
    _, gas2 = small_bed()
    resumed = CoupledSimulation(walls_only(), gas2, restart=state)
    assert resumed.steps == 40 and resumed.sim.time == state["clock"][0]
    resumed.step(15)
    for a, b in zip(final_state(resumed), reference):
        assert np.array_equal(a, b)
    assert resumed.sim.time == run.sim.time and resumed.gas.time == run.gas.time

    _, gas3 = small_bed()
    control = CoupledSimulation(walls_only(), gas3, restart=state)
    control.sim.invalidate()  # forces recomputed from full-step velocities
    control.step(15)
    assert not np.array_equal(control.sim.positions, reference[0])
