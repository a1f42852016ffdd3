"""Gas through a frozen packed bed on cells from 4 d to d / 2: with the exchange
smoothed over a length set by the particles (gas.filter_diameters = 2: L = 12 mm for
6 mm beads), the pressure gradient does not depend on the cell size.

The bed: a block cut from the settled 6 mm bed of the paper's box (its particles with
centres 3-9 cm above the floor, 10 diameters deep), frozen, in a box of its own with
gas entering uniformly at 0.4 m/s through the base, a do-nothing top and free-slip
sides; marched 40 steps of 5 ms to its steady state (the gradient then moves by less
than 1e-6 over five steps). Measured: the pressure drop from the inlet to the outlet
per height, less the gas column's weight.

References: (1) the grids against each other: the spread of the gradient over the
four grids within 1 % (measured 0.4 % on the central block and on the full
width). (2) Ergun's equation (Eq. 33) at the block's own void fraction, 1 - (the
volume of its particles) / (its volume), a figure that no grid enters: within 10 %,
the bound of the frozen-bed test (tests/coupling/test_frozen_bed.py: our drag is Di
Felice's, not Ergun's; measured +7.4..+7.8 % on the central block, whose core packs
denser, void 0.371; +0.8..+1.4 % on the full width, void 0.392). (3) The control:
centroid deposition on the cells of d / 2 misses the gradient by more than 30 %
(measured -48.9 % on the central block: a node's gas fraction reaches its floor of
0.1 where a bead's whole volume lands on a few nodes, and the gas goes round), so
the test tells the two apart. (Down to cells of about d the centroid's gradient
stays within 8 % too: +7.2, +7.9, +6.2 % at 4.25, 2.1, 1.06 d.)
"""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest
import ufl
from dolfinx import fem

from coupling import GasParticleExchange
from dem_core import ContactLaw, Simulation
from fem_gas import GasProperties, GasSolver, Inlet, box_mesh
from fem_gas.solver_options import ILU

ETA, RHO, D, U, G = 1.8e-5, 1.2, 0.006, 0.4, 9.81
BOTTOM, DEPTH = 0.03, 0.06  # the block's height range in the settled bed [m]
FILTER = 2.0 * D            # gas.filter_diameters = 2


def ergun(void: float) -> float:
    """Eq. 33 with the void fraction, at U [Pa/m]."""
    return (150 * ETA * (1 - void) ** 2 * U / (void ** 3 * D ** 2)
            + 1.75 * RHO * (1 - void) * U ** 2 / (void ** 3 * D))


def block(bed, x0: float, width: float) -> Simulation:
    """The bed's particles with centres in [x0, x0 + width] x [BOTTOM, BOTTOM + DEPTH] x
    [x0, x0 + width], moved to a box of their own, with the gas forces on."""
    x = bed.positions - [x0, BOTTOM, x0]
    keep = np.all((x > 0) & (x < [width, DEPTH, width]), axis=1)
    sim = Simulation(ContactLaw(stiffness=1e4, restitution=0.5, friction=0.1))
    sim.add_particles(x[keep], bed.radii[keep], 1000.0)
    sim.enable_gas("di_felice", density=RHO, viscosity=ETA)
    return sim


def steady_gradient(sim: Simulation, width: float, across: int,
                    filter_length: float | None, steady: float = 1e-6) -> float:
    h = width / across
    gm = box_mesh(size=(width, DEPTH, width), cells=(across, max(1, round(DEPTH / h)), across))
    gas = GasSolver(gm, GasProperties(RHO, ETA), {"inlet": Inlet((0, U, 0)), "outlet": "outlet",
                                                  "walls": "slip"},
                    discretisation="equal-order", field_degree=1, petsc_options=ILU)
    ex = GasParticleExchange(sim, gas, filter_length)
    ds = ufl.Measure("ds", domain=gm.mesh, subdomain_data=gm.facet_tags)
    drop = fem.form(gas.p / width ** 2 * ds(gm.tag("inlet")) - gas.p / width ** 2 * ds(gm.tag("outlet")))
    gradients = []
    for _ in range(40):
        ex.to_gas()
        gas.step(5e-3)
        ex.to_particles()
        gradients.append(fem.assemble_scalar(drop) / DEPTH - RHO * G)
    assert abs(gradients[-1] - gradients[-6]) < steady * gradients[-1]
    return gradients[-1]


@pytest.mark.parametrize("x0, width, grids", [
    (0.0255, 0.051, (2, 4, 8, 16)),  # the central block: 4.25, 2.1, 1.06, 0.53 d
    pytest.param(0.0, 0.102, (4, 8, 17, 34), marks=pytest.mark.slow),  # wall to wall
], ids=["central", "full-width"])
def test_gradient_independent_of_the_cell_size(settled_6mm_bed, x0, width, grids):
    sim = block(settled_6mm_bed[0], x0, width)
    void = 1.0 - np.sum(4 / 3 * np.pi * sim.radii ** 3) / (width ** 2 * DEPTH)
    reference = ergun(void)
    smoothed = [steady_gradient(sim, width, n, FILTER) for n in grids]
    for n, g in zip(grids, smoothed):
        print(f"\ncells of {width / n / D:.2f} d: {g:.1f} Pa/m, Ergun({void:.3f}) "
              f"{reference:.1f} ({g / reference - 1:+.2%})")
    assert (max(smoothed) - min(smoothed)) / np.mean(smoothed) < 0.01
    assert all(g == pytest.approx(reference, rel=0.10) for g in smoothed)
    finest = grids[-1]
    centroid = steady_gradient(sim, width, finest, None, steady=1e-4)
    print(f"centroid deposition on cells of {width / finest / D:.2f} d: "
          f"{centroid / reference - 1:+.1%}")
    assert abs(centroid / reference - 1) > 0.3
