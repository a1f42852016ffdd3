"""Packing fractions of a settled bed in an axis-aligned box (paper Table 2).

Definitions (the paper's words: eps_b is "the number of particles multiplied by the
volume of each particle divided by the total volume enclosing them"; eps is the bed
value without the wall effects):

* bed surface height H: the mean, over square columns of side d tiling the cross
  section, of the top (y + r) of the highest sphere whose centre lies in the column;
* bulk packing fraction eps_b = sum(V_p) / (A H), A the box cross-section;
* bed packing fraction eps: solid volume fraction inside the interior box that keeps
  2 d from the side walls and the base and 2 d below H, computed from exact
  sphere-box intersection volumes (chords along y, midpoint rule in x and z).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Packing:
    bed: float          #: eps, interior solid fraction
    bulk: float         #: eps_b, N V_p / (A H)
    height: float       #: H [m], measured from the base
    n: int


def bed_surface_height(x: np.ndarray, r: np.ndarray, lo, hi, column: float) -> float:
    """Mean column-top height of the spheres above the base lo[1]."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    nx = max(1, int(round((hi[0] - lo[0]) / column)))
    nz = max(1, int(round((hi[2] - lo[2]) / column)))
    ix = np.clip(((x[:, 0] - lo[0]) / (hi[0] - lo[0]) * nx).astype(int), 0, nx - 1)
    iz = np.clip(((x[:, 2] - lo[2]) / (hi[2] - lo[2]) * nz).astype(int), 0, nz - 1)
    top = np.full(nx * nz, -np.inf)
    np.maximum.at(top, ix * nz + iz, x[:, 1] + r)
    if np.isinf(top).any():
        raise ValueError("bed_surface_height: some columns hold no particle; "
                         "the bed does not cover the base")
    return float(top.mean() - lo[1])


def solid_fraction_in_box(x: np.ndarray, r: np.ndarray, box_lo, box_hi,
                          samples_per_diameter: int = 24) -> float:
    """Volume of the spheres inside [box_lo, box_hi] over the box volume."""
    box_lo, box_hi = np.asarray(box_lo, float), np.asarray(box_hi, float)
    h = 2.0 * r.max() / samples_per_diameter
    offs = (np.arange(samples_per_diameter) + 0.5) * h - r.max()
    dx, dz = np.meshgrid(offs, offs, indexing="ij")
    dx, dz = dx.ravel(), dz.ravel()
    total = 0.0
    # process in chunks to bound memory
    for s in range(0, len(x), 4096):
        xc, rc = x[s:s + 4096], r[s:s + 4096]
        px = xc[:, 0, None] + dx[None, :]
        pz = xc[:, 2, None] + dz[None, :]
        rho2 = dx[None, :] ** 2 + dz[None, :] ** 2
        half = np.sqrt(np.clip(rc[:, None] ** 2 - rho2, 0.0, None))
        y0 = np.maximum(xc[:, 1, None] - half, box_lo[1])
        y1 = np.minimum(xc[:, 1, None] + half, box_hi[1])
        inside = ((px >= box_lo[0]) & (px < box_hi[0]) & (pz >= box_lo[2]) & (pz < box_hi[2]))
        total += np.sum(np.clip(y1 - y0, 0.0, None) * inside) * h * h
    return total / float(np.prod(box_hi - box_lo))


def measure_packing(x: np.ndarray, r: np.ndarray, lo, hi) -> Packing:
    """Bed and bulk packing fractions of spheres settled in the box [lo, hi] (y up)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d = 2.0 * float(np.mean(r))
    height = bed_surface_height(x, r, lo, hi, column=d)
    area = (hi[0] - lo[0]) * (hi[2] - lo[2])
    bulk = float(np.sum(4.0 / 3.0 * np.pi * r ** 3) / (area * height))
    margin = 2.0 * d
    ilo = np.array([lo[0] + margin, lo[1] + margin, lo[2] + margin])
    ihi = np.array([hi[0] - margin, lo[1] + height - margin, hi[2] - margin])
    if np.any(ihi <= ilo):
        raise ValueError("measure_packing: bed too small for a 2 d wall margin")
    bed = solid_fraction_in_box(x, r, ilo, ihi)
    return Packing(bed=bed, bulk=bulk, height=height, n=len(x))
