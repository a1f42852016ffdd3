"""The small coupled bed of the coupling tests: 3 mm spheres above the floor of a
0.04 x 0.08 x 0.04 m box of gas with a weak upflow (0.3 m/s), 4 x 8 x 4 cells."""

import dolfinx_solver  # noqa: F401  (loads the MPI/PETSc libraries dolfinx needs)
import numpy as np

from dem_core import ContactLaw, Simulation
from fem_gas import GasProperties, GasSolver, Inlet, Wall, box_mesh

SIZE = (0.04, 0.08, 0.04)


def small_bed(discretisation: str = "equal-order"):
    """(sim, gas): 512 spheres on a 4.5 mm lattice, falling into the upflow."""
    sim = Simulation(ContactLaw(stiffness=1e4, restitution=0.5, friction=0.1))
    sim.add_box((0, 0, 0), SIZE)
    g = np.arange(0.003, 0.038, 0.0045)
    x = np.array([[a, b, c] for a in g for b in np.arange(0.01, 0.05, 0.0045) for c in g])
    sim.add_particles(x, 0.0015, 1000.0)
    gas = GasSolver(box_mesh(size=SIZE, cells=(4, 8, 4)), GasProperties(),
                    {"inlet": Inlet((0, 0.3, 0)), "outlet": "outlet", "walls": Wall(weak=True)},
                    discretisation=discretisation, field_degree=1)
    return sim, gas
