"""The gas solver's PETSc option sets (KSP and preconditioner), from which a scene's
gas.solver picks, and how a user's petsc_options go on top of them."""

from __future__ import annotations

#: MUMPS LU: robust, right for up to ~10^5 unknowns.
DIRECT = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps",
          "ksp_error_if_not_converged": True}
#: GMRES preconditioned by an LU factorisation that is kept while it works: the matrix
#: changes little from one step to the next (eps, beta, convection), so a few GMRES
#: iterations replace most factorisations. It is rebuilt every `refactor_every` solves,
#: or after a solve that needed more than `refactor_above` iterations (a fluidising
#: bed changes its matrix fast: 22-42 iterations per step with a fixed 10-step lag).
#: rtol 1e-8: far below the discretisation error, two iterations fewer than 1e-10.
#: Modified Gram-Schmidt: the classical variant's multi-dot kernel sums in an order
#: that depends on the vectors' memory alignment, so two processes running the same
#: case differed in the last bits (3 runs in 10); MGS makes runs, and restarts from a
#: checkpoint, reproducible bit for bit (10 of 10) at the cost of a few more dots.
LAGGED_LU = {"ksp_type": "gmres", "ksp_rtol": 1e-8, "ksp_atol": 1e-14,
             "ksp_gmres_restart": 50, "ksp_gmres_modifiedgramschmidt": True,
             "ksp_max_it": 200, "pc_type": "lu",
             "pc_factor_mat_solver_type": "mumps", "ksp_error_if_not_converged": True}

#: GMRES preconditioned by block ILU(0) on the 4 x 4 node blocks of equal order (block
#: Jacobi across ranks), rebuilt at every solve (it costs about one iteration). The
#: matrix is mass and drag dominated at coupling time steps, so ILU(0) needs ~30
#: iterations, each a fraction of an LU solve: on the paper's grid a coupled 6 mm
#: run's solve took 0.047 / 0.065 s per step at 0.8 / 1.6 m/s against the lagged LU's
#: 0.100 / 0.173 s, with no factor to store (an LU's is ~110 MB there). rtol 1e-10 on
#: the preconditioned residual: the answer within 3e-10 of LU's (1e-8 left 3e-8).
#: Not for Taylor-Hood: its pressure block is zero, and ILU(0) needs a diagonal.
ILU = {"ksp_type": "gmres", "ksp_rtol": 1e-10, "ksp_atol": 1e-14,
       "ksp_gmres_restart": 60, "ksp_gmres_modifiedgramschmidt": True, "ksp_max_it": 600,
       "pc_type": "bjacobi", "sub_pc_type": "ilu", "ksp_error_if_not_converged": True}

#: The option sets a scene's gas.solver names ("auto": ILU for equal order, whose
#: node blocks have a diagonal; the lagged LU for Taylor-Hood, whose pressure block has none).
OPTION_SETS = {"ilu": ILU, "lu": DIRECT, "lagged_lu": LAGGED_LU}


def solver_options(solver: str, discretisation: str, extra: dict) -> tuple[str, dict]:
    """The option set `solver` resolves to and its options with `extra` on top."""
    if solver == "auto":
        solver = "ilu" if discretisation == "equal-order" else "lagged_lu"
    return solver, dict(OPTION_SETS[solver], **extra)
