"""What a gas solve that did not converge tells its user: the step, the Krylov
reason and residuals, the cell CFL, the smallest gas fraction and the likely cause."""

from __future__ import annotations

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc


def failure_report(ksp, mesh, velocity: np.ndarray, dt: float, inputs, eps: np.ndarray,
                   step: int, time: float) -> str:
    """`velocity` (nodes, d): the last velocity; dt 0 for a steady solve; `inputs`: the
    arrays that must be finite (right-hand side, fields, last velocity)."""
    reason = ksp.getConvergedReason()
    names = {v: k for k, v in vars(PETSc.KSP.ConvergedReason).items() if isinstance(v, int)}
    history = ksp.getConvergenceHistory()
    residuals = (f"residual {history[0]:.3g} -> {history[-1]:.3g}" if len(history)
                 else f"residual {ksp.getResidualNorm():.3g}")
    rtol, _, _, max_it = ksp.getTolerances()
    tdim = mesh.topology.dim
    h = mesh.h(tdim, np.arange(mesh.topology.index_map(tdim).size_local, dtype=np.int32))
    speed = np.linalg.norm(velocity, axis=1)
    cfl = mesh.comm.allreduce(float(speed.max(initial=0.0)), op=MPI.MAX) * dt / \
        mesh.comm.allreduce(float(h.min(initial=np.inf)), op=MPI.MIN)
    eps_min = mesh.comm.allreduce(float(eps.min(initial=1.0)), op=MPI.MIN)
    if not all(np.isfinite(a).all() for a in inputs):
        cause = "NaN or inf in the inputs (fields, previous velocity)"
    elif cfl > 5.0:
        cause = f"a gas step too long for the flow (cell CFL {cfl:.2g}): lower gas_dt"
    elif reason == PETSc.KSP.ConvergedReason.DIVERGED_MAX_IT:
        cause = (f"too few iterations for this preconditioner (max {max_it}): a kept LU "
                 f"that no longer fits (lower refactor_every or use solver 'lu') or an "
                 f"iterative option too weak for the problem")
    else:
        cause = f"an ill-conditioned system (smallest gas fraction {eps_min:.3g})"
    return (f"gas solve did not converge at step {step} (t = {time:.6g} s): "
            f"KSP {names.get(reason, reason)} after {ksp.getIterationNumber()} iterations, "
            f"{residuals} (rtol {rtol:g}); cell CFL {cfl:.2g}, smallest eps {eps_min:.3g}. "
            f"Likely cause: {cause}")
