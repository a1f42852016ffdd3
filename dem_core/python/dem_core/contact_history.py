"""Contact history keyed by particle ids: what a checkpoint or a rank hand-over must
carry so that a restarted or moved particle keeps its contacts' springs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactHistory:
    """pair_ids[k] = (a, b): pair_springs[k] holds the history of a relative to b, one
    row of the law's history width: the tangential spring [m], then (rolling law
    "epsd") the rolling spring torque [N m]. Wall contacts: particle id, wall key,
    history row and contact normal."""

    pair_ids: np.ndarray
    pair_springs: np.ndarray
    wall_ids: np.ndarray
    wall_keys: np.ndarray
    wall_springs: np.ndarray
    wall_normals: np.ndarray

    def for_particles(self, ids) -> "ContactHistory":
        """The springs that involve any of `ids` (e.g. particles handed to a rank)."""
        ids = np.asarray(ids, dtype=np.int64)
        pairs = np.isin(self.pair_ids, ids).any(axis=1)
        walls = np.isin(self.wall_ids, ids)
        return ContactHistory(self.pair_ids[pairs], self.pair_springs[pairs],
                              self.wall_ids[walls], self.wall_keys[walls],
                              self.wall_springs[walls], self.wall_normals[walls])
