"""Case script for tests/coupling/test_parallel_coupling.py, run serially and under mpiexec: a
packed bed of 6 mm spheres (a 17 x 10 x 17 lattice resting on the floor, 2,890
spheres) in a 0.102 x 0.153 x 0.102 m box of 10 x 15 x 10 cells cut in slabs, gas
entering at 0.3 m/s (a quarter of lift-off), 10 coupled steps with MUMPS LU. Prints
the pressure drop over the box (area means over inlet and outlet), the total drag,
the particle count and the DEM's halo/redistribution time."""

import json

import dolfinx_solver  # noqa: F401
import numpy as np
from mpi4py import MPI

from coupling import CoupledSimulation
from coupling.partition import MeshPartition
from dem_core import ContactLaw
from dem_core.parallel import DistributedSimulation
from fem_gas import GasProperties, GasSolver, Inlet, Wall, box_mesh
from fem_gas.measures import boundary_mean

SIZE, D = (0.102, 0.153, 0.102), 0.006


mesh = box_mesh(SIZE, (10, 15, 10), comm=MPI.COMM_WORLD, slab_axis=0)
sim = DistributedSimulation(MeshPartition(mesh), ContactLaw(1e4, 0.5, 0.1))
sim.add_box((0, 0, 0), SIZE)
g = np.stack(np.meshgrid(np.arange(17), np.arange(10), np.arange(17), indexing="ij"),
             -1).reshape(-1, 3)
sim.add_particles(D / 2 + g * (D + 1e-5), D / 2, 1000.0, replicated=True)
gas = GasSolver(mesh, GasProperties(), {"inlet": Inlet((0, 0.3, 0)), "outlet": "outlet",
                                        "walls": Wall(weak=True)})
run = CoupledSimulation(sim, gas)
run.step(10)
result = {"dp": boundary_mean(gas, "inlet")() - boundary_mean(gas, "outlet")(),
          "drag_y": float(run.exchange.drag_on_particles()[1]), "count": sim.global_count(),
          "ranks": MPI.COMM_WORLD.size, "y_mean": float(sim.gather("positions")[0][:, 1].mean())}
result.update({k: MPI.COMM_WORLD.allreduce(v, op=MPI.MAX) for k, v in sim.timing.items()})
if MPI.COMM_WORLD.rank == 0:
    print("RESULT " + json.dumps(result))
