"""The gas's physical properties."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Standard gravity [m/s^2], along -y (y is up in 2D and 3D alike).
STANDARD_GRAVITY = 9.81


@dataclass(frozen=True)
class GasProperties:
    density: float = 1.2            #: rho_g [kg/m^3]
    viscosity: float = 1.8e-5       #: eta [Pa s]
    gravity: tuple | None = None    #: [m/s^2]; None: 9.81 along -y in the mesh's dimension

    def __post_init__(self) -> None:
        if not self.density > 0:
            raise ValueError(f"gas density must be > 0 (kg/m^3), got {self.density}")
        if not self.viscosity > 0:
            raise ValueError(f"gas viscosity must be > 0 (Pa s), got {self.viscosity}")
        if self.gravity is not None and len(self.gravity) not in (2, 3):
            raise ValueError(f"gravity must have 2 (2D) or 3 (3D) components, got "
                             f"{self.gravity}")

    def gravity_vector(self, dim: int) -> np.ndarray:
        """g in `dim` dimensions; a given g must have that many components."""
        if self.gravity is None:
            return -STANDARD_GRAVITY * np.eye(dim)[1]
        if len(self.gravity) != dim:
            raise ValueError(f"gravity {tuple(self.gravity)} has {len(self.gravity)} "
                             f"components but the gas mesh is {dim}D: give {dim}")
        return np.asarray(self.gravity, dtype=float)
