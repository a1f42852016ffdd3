"""Exchange conservation on 1 or more MPI ranks: random particles in the paper's box
(each rank keeps those whose centres lie in its owned cells), a non-uniform gas
velocity, random particle velocities; one deposit. Arguments: hex|tet, then
optionally a filter length [m] and "taylor-hood". Prints global totals as JSON.
Run serially and under mpiexec by tests/coupling/test_exchange_balance.py."""

import json
import sys

import dolfinx_solver  # noqa: F401
import numpy as np
from mpi4py import MPI

from coupling import GasParticleExchange, ParticleLocator
from dem_core import ContactLaw, Simulation
from fem_gas import GasProperties, GasSolver, Inlet, box_mesh

hexahedra = sys.argv[1] == "hex"
filter_length = next((float(a) for a in sys.argv[2:] if a[0].isdigit()), None)
discretisation = "taylor-hood" if "taylor-hood" in sys.argv else "equal-order"
gm = box_mesh(cells=(5, 15, 5), hexahedra=hexahedra)
comm = gm.mesh.comm
rng = np.random.default_rng(7)
n = 4000
x = rng.uniform(0.002, 0.998, (n, 3)) * np.array([0.102, 0.306, 0.102])
radii = rng.uniform(0.001, 0.002, n)
velocities = rng.normal(0.0, 0.3, (n, 3))
# this rank's particles: centres in its owned cells (each rank owns the particles of
# its own cells, as dem_core.parallel decomposes a run)
cells = ParticleLocator(gm).initial_cells(x)
mine = (cells >= 0) & (cells < gm.mesh.topology.index_map(3).size_local)

sim = Simulation(ContactLaw(friction=0.0), gravity=(0, 0, 0), overlap_limit=0.0)  # random cloud
sim.add_particles(x[mine], radii[mine], 1000.0, velocities=velocities[mine],
                  ids=np.flatnonzero(mine))
sim.enable_gas("di_felice", density=1.2, viscosity=1.8e-5)
gas = GasSolver(gm, GasProperties(), {"inlet": Inlet((0, 1.0, 0)), "outlet": "outlet",
                                      "walls": "slip"},
                discretisation=discretisation, field_degree=1)
ex = GasParticleExchange(sim, gas, filter_length)
# The gas's unknown is j = eps u: set the particles' gas fraction first, then the
# interstitial velocity, so that the second deposit's particles see the u that the
# gas's drag term reads.
ex.to_gas()
gas.set_initial_velocity(lambda p: np.vstack([0.2 * np.sin(30 * p[1]), 1.0 + 5 * p[0],
                                              0.1 * np.cos(40 * p[2])]))
ex.to_gas()

total = lambda a: comm.allreduce(np.asarray(a, dtype=float), op=MPI.SUM)  # noqa: E731
deposited = total(np.sum((1.0 - gas.eps.x.array) * ex.ops.nodal_volume
                         * (np.arange(len(gas.eps.x.array)) < gas.E.dofmap.index_map.size_local)))
result = {
    "ranks": comm.size,
    "n": int(total(sim.n_particles)),
    "particle_volume": float(total(np.sum(4 / 3 * np.pi * sim.radii ** 3))),
    "deposited_volume": float(deposited),
    "clamped": int(total(ex.ops.clamped_nodes)),
    "dem_drag": total(ex.particle_drag().sum(axis=0)).tolist(),
    "drag_on_particles": ex.drag_on_particles().tolist(),
    "drag_on_gas": ex.drag_on_gas().tolist(),
    "drag_scale": float(total(np.abs(ex.particle_drag()).sum())),
}
if comm.rank == 0:
    print("RESULT " + json.dumps(result))
