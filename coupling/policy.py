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


#: Smoothing lengths (coupling.smoothing) from this many diameters of the largest
#: particle let gas cells be smaller than the particles: on a frozen 6 mm bed, cells
#: from 4 d to d / 2 give the same pressure gradient to 0.4 % at L = 2 d, where
#: centroid deposition misses it by +45 % on cells of d; coupled, at L = d on cells of
#: d, a bed's packed branch and lift-off are within 5 % (docs/validation/packed_bed_gradient.md).
SMOOTHING_FOR_FINE_CELLS = 1.0


def cell_size_problem(smallest_edge: float, largest_diameter: float, skin: float,
                      filter_length: float | None) -> str | None:
    """Why gas cells with edges down to `smallest_edge` cannot carry particles up to
    `largest_diameter` (contact skin `skin`) with the deposition of `filter_length`,
    or None where they can: centroid deposition (or a kernel narrower than the
    particle) needs cells no smaller than the contact cut-off, as it puts a whole
    particle's volume and drag on the corners of one cell."""
    cutoff = largest_diameter + skin
    if smallest_edge >= cutoff or (filter_length or 0.0) >= SMOOTHING_FOR_FINE_CELLS * \
            largest_diameter:
        return None
    kernel = (f"a smoothing length of {filter_length * 1e3:.3g} mm" if filter_length
              else "particle-centroid deposition")
    return (f"the smallest gas cell edge, {smallest_edge * 1e3:.3g} mm, is below the contact "
            f"cut-off {cutoff * 1e3:.3g} mm (largest diameter {largest_diameter * 1e3:.3g} mm "
            f"+ skin), where {kernel} puts a whole particle on one cell's corners: smooth "
            f"over at least {SMOOTHING_FOR_FINE_CELLS:g} diameter (gas.filter_diameters = 1 "
            f"to 2, docs/theory/exchange.md), or coarsen the mesh there, or use smaller "
            f"particles")
