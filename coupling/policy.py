"""How a coupled run steps: the gas time step, its stability limit against the
particles' drag response time, and when the gas forces may be held over a gas step
(derived in docs/theory/coupling.md). Plain numbers, no gas solver: a scene decides
these before it builds one, and a run without gas imports nothing of dolfinx."""

from __future__ import annotations

import numpy as np

from dem_core.simulation import fine_drag

#: Gas time step the coupled loop aims for when none is given [s].
DEFAULT_GAS_DT = 2e-3


#: gas_dt <= this x the particles' drag response time (docs/theory/coupling.md).
TAU_FRACTION = 0.5


def response_time(drag: str, diameter: float, fine_diameter: float, density: float,
                  gas_fraction: float, slip: float, gas_density: float,
                  viscosity: float) -> float:
    """m_p |u_r| / |F_drag| of a particle of `diameter` whose drag is s^3 x that of
    one of `fine_diameter` (s = diameter / fine_diameter; Eq. 25, 28: the coarse grain
    keeps the fine particles' response time), at slip `slip` [s]."""
    s = diameter / fine_diameter
    force = s ** 3 * np.linalg.norm(fine_drag(drag, (0.0, slip, 0.0), gas_fraction, fine_diameter,
                                         gas_density, viscosity))
    return density * np.pi / 6.0 * diameter ** 3 * slip / force


def stable_gas_dt(gas_dt: float, tau: float) -> float:
    """gas_dt, capped at TAU_FRACTION x the drag response time tau."""
    return min(gas_dt, TAU_FRACTION * tau)


#: Gas forces may be held over gas_dt <= this x the drag response time:
#: even a tau_p 2.7x below its estimate leaves gas_dt at 5.4 % of it, 13-16x inside
#: the held forces' stability limit (eps 0.35-0.42), and the lag bound gas_dt/tau_p
#: is 2 % of the slip at the estimate.
HOLD_TAU_FRACTION = 0.02


def can_hold_forces(gas_dt: float, tau: float) -> bool:
    """Whether the gas forces may be held over gas_dt for drag response time tau."""
    return bool(gas_dt <= HOLD_TAU_FRACTION * tau)


def coupling_interval_for(dem_dt: float, gas_dt: float | None) -> int:
    """Number of DEM steps per gas step: gas_dt (default DEFAULT_GAS_DT) rounded to a
    whole number of DEM steps, at least one."""
    target = DEFAULT_GAS_DT if gas_dt is None else gas_dt
    if not target > 0:
        raise ValueError(f"gas_dt must be > 0 (s), got {gas_dt}")
    return max(1, int(round(target / dem_dt)))
