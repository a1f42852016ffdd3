# dolfinx_solver loads the MPI/PETSc libraries dolfinx needs: it must come first.
import dolfinx_solver  # noqa: F401
