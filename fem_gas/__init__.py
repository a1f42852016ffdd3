"""gasgrain's gas: a dolfinx solver for volume-averaged incompressible flow."""

from fem_gas.boundary import Inlet, Outlet, Slip, Velocity, Wall
from fem_gas.mesh_io import GasMesh, box_mesh, read_msh
from fem_gas.solver import GasProperties, GasSolver

__all__ = ["GasMesh", "GasProperties", "GasSolver", "Inlet", "Outlet", "Slip", "Velocity",
           "Wall", "box_mesh", "read_msh"]
