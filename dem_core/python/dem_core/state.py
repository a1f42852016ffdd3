"""A DEM run's complete state as flat arrays: what a checkpoint holds so that a
restarted run continues bit for bit.

Besides positions and velocities a bit-exact restart needs (a) the last step's forces
and torques (velocity Verlet's damping was evaluated at half-step velocities, which a
recomputation cannot reproduce), (b) the contact history keyed by ids, (c) the clock,
(d) with gas forces on, the gas state held at each particle, and (e) the neighbour
list built at the same step from the same positions: capture() therefore asks the
running simulation to rebuild its list before its next step, as the restarted one will.
Walls, contact model (its materials, which the particles' material rows index) and
gravity are the scene's; the caller re-creates them.
"""

from __future__ import annotations

import numpy as np

from dem_core.contact_history import ContactHistory
from dem_core.simulation import Simulation

_PARTICLE = ("positions", "velocities", "angular_velocities", "radii", "densities", "ids",
             "materials")
_GAS = ("gas_velocity", "gas_fraction", "pressure_gradient", "drag_scale", "gas_force")
_HISTORY = tuple(ContactHistory.__dataclass_fields__)
#: The keys of a captured state with a row per particle (in the simulation's row order).
PER_PARTICLE = _PARTICLE + ("forces", "torques") + _GAS


def capture(sim: Simulation) -> dict[str, np.ndarray]:
    """Copies of everything the run needs to continue; the running simulation rebuilds
    its neighbour list at its next step (see the module docstring). Forces an edit left
    stale (a removal) are brought up to date first: the next step would recompute them
    from the current state, which a restart could not."""
    sim.update_forces()
    state = {name: np.array(getattr(sim, name)) for name in _PARTICLE}
    state.update(forces=np.array(sim.forces), torques=np.array(sim.torques),
                 clock=np.array([sim.time, sim.dt]), steps=np.array([sim.steps]),
                 gas_on=np.array([sim.gas_enabled]))
    if sim.gas_enabled:
        state.update({name: np.array(getattr(sim, name)) for name in _GAS})
    history = sim.contact_history()
    state.update({f"history_{f}": np.asarray(getattr(history, f)) for f in _HISTORY})
    sim.invalidate_list()
    return state


def restore(sim: Simulation, state: dict[str, np.ndarray]) -> None:
    """Put a captured state into `sim`, which holds the scene's walls and contact law
    (and gas forces enabled, if the captured run had them) but no particles yet."""
    if sim.n_particles:
        raise ValueError("restore needs a simulation without particles (walls only)")
    if bool(state["gas_on"][0]) != sim.gas_enabled:
        raise ValueError("the checkpoint was taken with gas forces "
                         f"{'on' if state['gas_on'][0] else 'off'}; enable_gas() to match")
    sim.add_particles(state["positions"], state["radii"], state["densities"],
                      state["velocities"], ids=state["ids"],
                      material=state["materials"] if "materials" in state else None)
    sim.angular_velocities[:] = state["angular_velocities"]
    time, dt = state["clock"]
    sim.dt = float(dt)
    sim.set_clock(float(time), int(state["steps"][0]))
    if sim.gas_enabled:
        for name in _GAS:
            getattr(sim, name)[:] = state[name]
    sim.set_contact_history(ContactHistory(**{f: state[f"history_{f}"] for f in _HISTORY}))
    sim.restore_forces(state["forces"], state["torques"])
