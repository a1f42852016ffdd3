"""What a gas run continues from: the GasSolver's fields and clock as flat arrays
(checkpoints, and fem_gas.transfer's move to another partition)."""

from __future__ import annotations

import numpy as np


class GasCheckpoint:
    """The checkpoint part of fem_gas.solver.GasSolver (which provides the fields,
    the clock, _subscales, _update_interstitial and _since_factor)."""

    #: The fields a run continues from (this rank's dof values; restore on the same
    #: mesh partition).
    _STATE_FIELDS = ("j", "p", "_j_n", "_j_nm1", "eps", "_eps_n", "_eps_nm1", "beta",
                     "solid_velocity", "body_force")

    def state_functions(self) -> dict:
        """{checkpoint key: Function} of the fields a run continues from (what
        capture_state copies and fem_gas.transfer moves to another partition)."""
        out = {f"gas{name}" if name.startswith("_") else f"gas_{name}": getattr(self, name)
               for name in self._STATE_FIELDS}
        if self._subscales is not None:
            out["gas_subscale"] = self._subscales.current
        return out

    def capture_state(self) -> dict[str, np.ndarray]:
        """Copies of the fields and the clock. The kept preconditioner (LAGGED_LU) is
        rebuilt at the next solve, here as in a run restarted from this state, so that
        both continue with the same factorisation."""
        state = {key: f.x.array.copy() for key, f in self.state_functions().items()}
        state["gas_clock"] = np.array([self.time, self.steps], dtype=float)
        self._since_factor = 0
        return state

    def restore_state(self, state: dict[str, np.ndarray]) -> None:
        """Continue from capture_state() of a solver on the same mesh and partition."""
        for key, f in self.state_functions().items():
            if key not in state:
                raise ValueError(f"checkpoint has no field {key}: it was written by a "
                                 f"gasgrain older than this gas solver's formulation")
            target = f.x.array
            if state[key].shape != target.shape:
                raise ValueError(f"checkpoint field {key} has {state[key].shape[0]} values, "
                                 f"this mesh {target.shape[0]}: not the same gas mesh")
            target[:] = state[key]
        self.time, steps = state["gas_clock"]
        self.steps = int(steps)
        self._update_interstitial()
        self._since_factor = 0
