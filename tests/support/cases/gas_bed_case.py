"""A small coupled-bed-like gas problem (eps 0.4 in the lower two thirds, drag there,
no-slip walls, uniform inflow), stepped 3 times; prints global results as JSON.
Run serially and under mpiexec by tests/fem_gas/test_parallel.py."""

import json
import sys

import dolfinx_solver  # noqa: F401
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fem_gas import GasProperties, GasSolver, Inlet, box_mesh

discretisation = sys.argv[1]
gm = box_mesh(size=(0.102, 0.306, 0.102), cells=(4, 12, 4))
s = GasSolver(gm, GasProperties(), {"inlet": Inlet((0, 0.8, 0)), "outlet": "outlet",
                                    "walls": "wall"}, discretisation=discretisation)
s.set_fields(eps=lambda x: np.where(x[1] < 0.204, 0.4, 1.0),
             beta=lambda x: np.where(x[1] < 0.204, 2000.0, 0.0))
for _ in range(3):
    s.step(2e-3)
comm = gm.mesh.comm
total = lambda form: comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM)  # noqa: E731
dx = ufl.dx(metadata={"quadrature_degree": 6})
result = {"u_l2": float(np.sqrt(total(ufl.inner(s.u, s.u) * dx))),
          "p_mean": float(total(s.p * dx)), "p_l2": float(np.sqrt(total(s.p * s.p * dx))),
          "ranks": comm.size}
if comm.rank == 0:
    print("RESULT " + json.dumps(result))
