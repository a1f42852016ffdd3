"""Mass conservation where a bed ends inside the column: the superficial flux is the
inflow through every layer of cells, and equal to it in the velocity unknown itself
away from the bed's top.

The flow: a frozen FCC bed of solid fraction 0.70 (gas fraction 0.30) from the floor
to y = 6 cm in a 0.04 x 0.12 x 0.04 m box, gas entering at U = 0.3 m/s through the
floor, a do-nothing top, free-slip sides; marched 40 steps of 5 ms to its steady
state. Centroid deposition puts the bed's top into the cells whose nodes' gas
fraction lies between 0.3 and 1 (two cells on either grid: "the jump").

References, each from mass conservation of a steady flow, computed without the
solver: (1) the flux through every layer of cells as the continuity equation counts
it, the velocity unknown j = eps u plus the stabilisation's subscale
(fem_gas.measures.layer_flux), equals U times the section: round-off, bound 1e-10
(measured 1e-14). (2) The flux of j alone through every layer more than one cell
from the jump: within 0.5 % of U times the section (measured 0.25 % on 10 mm cells,
0.14 % on 5 mm). (3) The interstitial velocity u = j / eps at every bed node more
than a cell from the jump and more than two lattice cells (1 cm) from the inlet:
within 2 % of U / eps (measured 0.6 % and 0.3 %). Within the jump the subscale carries the rest: j's flux reads -10.7,
-8.7, +1.2 % through the layers from one below the jump (10 mm), -9.7, -7.0, +2.8 %
(5 mm). The inlet's nodes see a gas fraction of 0.21-0.39 across the section (the
lattice's floor), and the nodes above the jump the lattice top's own lateral
structure (0.61-0.69 at 5 mm): there u varies across the section by up to 17 %,
which slip walls and air's viscosity carry up to the outlet, while every layer's
flux holds. (4) Taylor-Hood, without a subscale: j's own flux equals the inflow
through every layer, 1e-10.
"""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest

from coupling import GasParticleExchange
from dem_core import Simulation
from fem_gas import GasProperties, GasSolver, Inlet, box_mesh
from fem_gas.measures import layer_flux

SIZE, A_FCC, U, TOP = (0.04, 0.12, 0.04), 0.005, 0.3, 0.06
SECTION = SIZE[0] * SIZE[2]


def steady_bed(h: float, discretisation: str = "equal-order") -> GasSolver:
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) + 0.25
    ijk = np.array([[i, j, k] for i in range(8) for j in range(round(TOP / A_FCC))
                    for k in range(8)])
    sim = Simulation(overlap_limit=0.0)
    d = A_FCC * (0.7 * 6 / (4 * np.pi)) ** (1 / 3)  # FCC of solid fraction 0.70
    sim.add_particles(((ijk[:, None] + basis) * A_FCC).reshape(-1, 3), 0.5 * d, 1000.0)
    sim.enable_gas("di_felice", density=1.2, viscosity=1.8e-5)
    gas = GasSolver(box_mesh(size=SIZE, cells=[round(s / h) for s in SIZE]),
                    GasProperties(1.2, 1.8e-5),
                    {"inlet": Inlet((0, U, 0)), "outlet": "outlet", "walls": "slip"},
                    discretisation=discretisation, field_degree=1)
    ex = GasParticleExchange(sim, gas)
    for _ in range(40):
        ex.to_gas()
        gas.step(5e-3)
        ex.to_particles()
    return gas


def jump_span(gas) -> tuple[float, float]:
    """The heights of the first and the last node bounding the cells where eps varies."""
    y = gas.Q.tabulate_dof_coordinates()[:, 1]
    between = (gas.eps.x.array > 0.3 + 1e-6) & (gas.eps.x.array < 1 - 1e-6) & (y > 0.01)
    heights = np.unique(np.round(y, 9))
    inside = np.unique(np.round(y[between], 9))
    return heights[heights < inside.min()].max(), heights[heights > inside.max()].min()


@pytest.mark.parametrize("h", [0.01, 0.005])
def test_superficial_flux_through_every_layer(h):
    gas = steady_bed(h)
    lo, hi = jump_span(gas)
    assert hi - lo == pytest.approx(2 * h)
    layers = np.arange(h / 2, SIZE[1], h)
    fluxes = [layer_flux(gas, (0, y, 0), (0, 1, 0))() for y in layers]
    for y, f in zip(layers, fluxes):
        print(f"layer at {100 * y:.2f} cm: j {f.resolved / (U * SECTION) - 1:+.3%}, "
              f"subscale {f.subscale / (U * SECTION):+.3%}")
        assert f.total == pytest.approx(U * SECTION, rel=1e-10)
    away = [f for y, f in zip(layers, fluxes)
            if y + h / 2 < lo - h - 1e-9 or y - h / 2 > hi + h + 1e-9]
    assert len(away) >= 6
    assert all(f.resolved == pytest.approx(U * SECTION, rel=5e-3) for f in away)

    x = gas.V.tabulate_dof_coordinates()
    bed = (x[:, 1] > 2 * A_FCC + 1e-9) & (x[:, 1] < lo - h * 1.5)
    interstitial = gas.u.x.array.reshape(-1, 3)[bed, 1]
    assert bed.sum() >= 25 and np.all(np.isclose(gas.eps.x.array[bed], 0.3))
    assert interstitial == pytest.approx(U / 0.3, rel=0.02)


def test_taylor_hood_conserves_the_flux_of_its_velocity():
    gas = steady_bed(0.01, "taylor-hood")
    for y in np.arange(0.005, SIZE[1], 0.01):
        f = layer_flux(gas, (0, y, 0), (0, 1, 0))()
        assert f.subscale == 0.0
        assert f.resolved == pytest.approx(U * SECTION, rel=1e-10)
