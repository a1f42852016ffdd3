"""Boundary conditions of the gas, attached to the mesh's named boundary groups."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Inlet:
    """Prescribed *superficial* velocity U (m/s): the gas velocity there is U / eps.
    `velocity` is a vector of the mesh's dimension (2 or 3 components) or a callable
    x -> (d, n) array (a profile); None: 1 m/s along +y."""

    velocity: tuple | Callable | None = None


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
    """Prescribed interstitial velocity: a vector of the mesh's dimension, a callable
    x -> (d, n) array or a UFL expression, re-evaluated at every step (it may read
    Constants such as a time)."""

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


def vector_values(value, x: np.ndarray, dim: int) -> np.ndarray:
    """A constant vector (None: 1 m/s along +y) or a callable profile evaluated at
    points x (3, n; dolfinx pads 2D points with z = 0) as a (dim, n) array."""
    if value is None:
        value = np.eye(dim)[1]
    if callable(value):
        out = np.asarray(value(x), dtype=float)
        if out.size != dim * x.shape[1]:
            raise ValueError(f"a boundary velocity profile must return {dim} components "
                             f"per point (the mesh is {dim}D), got shape {out.shape}")
        return out.reshape(dim, -1)
    v = np.asarray(value, dtype=float)
    if v.shape != (dim,):
        raise ValueError(f"a boundary velocity on this {dim}D mesh must have {dim} "
                         f"components, got {value!r}")
    return np.tile(v[:, None], (1, x.shape[1]))
