"""A gas solver's fields moved between two partitions of one mesh (a decomposed run
repartitioned): every degree of freedom, a Lagrange node or a quadrature point, is
named by its coordinates, which do not depend on the partition (the same mesh file,
the same cells); the old partition's are gathered on every rank and each rank of the
new one looks its own up, the coordinates rounded to a ten-thousandth of the smallest
cell (two dofs lie further apart; round-off lies far below)."""

from __future__ import annotations

import numpy as np

#: The rounding of the coordinates that name the dofs, in smallest cells.
QUANTUM = 1e-4


def gathered(functions: dict, comm) -> dict:
    """{key: (coordinates, values)} of all ranks' owned dofs of each Function
    (collective)."""
    out = {}
    for key, f in functions.items():
        space = f.function_space
        owned, bs = space.dofmap.index_map.size_local, space.dofmap.index_map_bs
        points = space.tabulate_dof_coordinates()[:owned]
        values = f.x.array[:owned * bs].reshape(owned, bs)
        out[key] = (np.concatenate(comm.allgather(points)),
                    np.concatenate(comm.allgather(values)))
    return out


def restore(functions: dict, data: dict, cell_size: float) -> None:
    """Each Function's local dofs (owned and ghost) from gathered()'s data of the same
    mesh on another partition; a dof not found there raises ValueError."""
    for key, f in functions.items():
        points, values = data[key]
        at = _lookup(points, f.function_space.tabulate_dof_coordinates(), QUANTUM * cell_size)
        if (at < 0).any():
            raise ValueError(f"gas field {key}: a dof of the new partition is not one of the "
                             f"old partition's: not the same mesh")
        f.x.array[:] = values[at].reshape(-1)


def _lookup(old: np.ndarray, new: np.ndarray, quantum: float) -> np.ndarray:
    """For each point of `new`, the row of `old` at the same rounded place (-1: none)."""
    keys = np.round(np.concatenate([old, new]) / quantum).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    row = np.full(inverse.max(initial=-1) + 1, -1, dtype=np.int64)
    row[inverse[:len(old)]] = np.arange(len(old))
    return row[inverse[len(old):]]
