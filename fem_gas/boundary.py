"""Boundary conditions of the gas, attached to the mesh's named boundary groups."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Inlet:
    """Prescribed *superficial* velocity U (m/s): the gas velocity there is U / eps.
    `velocity` is a 3-vector or a callable x -> (3, n) array (a profile)."""

    velocity: tuple | Callable = (0.0, 1.0, 0.0)


@dataclass(frozen=True)
class Outlet:
    """Outflow with a prescribed traction eps (tau n - p n) = t; t = 0 by default
    ("do-nothing": p = 0 in plug flow). `traction` is a UFL vector expression."""

    traction: object = None


@dataclass(frozen=True)
class Wall:
    """No-slip: u = 0; strongly (Dirichlet) or, with weak=True, by Nitsche's method
    with a penalty of `penalty` x eps eta / h (better on grids coarser than the wall
    boundary layer, e.g. a packed bed at the DEM coupling scale)."""

    weak: bool = False
    penalty: float = 100.0


@dataclass(frozen=True)
class Slip:
    """Free slip: u.n = 0 and no tangential traction, imposed weakly (Nitsche) with a
    penalty of `penalty` x eps eta / h; any wall shape."""

    penalty: float = 100.0


@dataclass(frozen=True)
class Velocity:
    """Prescribed interstitial velocity: a 3-vector, a callable x -> (3, n) array or a
    UFL expression, re-evaluated at every step (it may read Constants such as a time)."""

    value: tuple | Callable


BoundaryCondition = Inlet | Outlet | Wall | Slip | Velocity

_BY_NAME = {"inlet": Inlet, "outlet": Outlet, "wall": Wall, "slip": Slip}


def parse_boundary(name: str, spec) -> BoundaryCondition:
    """A condition object from an object or a kind name ('inlet', 'outlet', 'wall',
    'slip'); errors name the boundary and the allowed kinds."""
    if isinstance(spec, (Inlet, Outlet, Wall, Slip, Velocity)):
        return spec
    if isinstance(spec, str) and spec in _BY_NAME:
        return _BY_NAME[spec]()
    raise ValueError(f"boundary '{name}': unknown condition {spec!r}; use one of "
                     f"{sorted(_BY_NAME)} or a fem_gas.boundary class")


def vector_values(value, x: np.ndarray) -> np.ndarray:
    """Evaluate a constant vector or a callable profile at points x (3, n)."""
    if callable(value):
        return np.asarray(value(x), dtype=float).reshape(3, -1)
    v = np.asarray(value, dtype=float)
    if v.shape != (3,):
        raise ValueError(f"a boundary velocity must have three components, got {value!r}")
    return np.tile(v[:, None], (1, x.shape[1]))
