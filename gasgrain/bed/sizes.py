"""Particle sizes of a species: one size, or drawn from a distribution (uniform,
normal or log-normal by number, truncated; a table of mass fractions per size class).

A table gives mass fractions, as a sieve analysis does; the draws are by number, so
class i is drawn with probability w_i / d_i^3 (normalised): a class's mass is its
count times d_i^3."""

from __future__ import annotations

import math

import numpy as np

from gasgrain.bed.model import Species

#: Draws of a truncated distribution's mean (mean_particle_mass): +-1 % at 1e4.
_MEAN_DRAWS = 20_000


def bounds(s: Species) -> tuple[float, float]:
    """The smallest and largest size drawn."""
    if s.distribution == "single":
        return s.diameter, s.diameter
    if s.distribution == "table":
        d = [row[0] for row in s.sizes]
        return min(d), max(d)
    if s.distribution == "normal":
        lo, hi = s.diameter - 3 * s.std, s.diameter + 3 * s.std
    elif s.distribution == "lognormal":
        lo, hi = s.diameter * math.exp(-3 * s.sigma), s.diameter * math.exp(3 * s.sigma)
    else:
        lo, hi = s.min_diameter, s.max_diameter
    return s.min_diameter or lo, s.max_diameter or hi


def draw(s: Species, n: int, rng: np.random.Generator) -> np.ndarray:
    """n diameters [m] of species s."""
    if s.distribution == "single":
        return np.full(n, s.diameter)
    if s.distribution == "table":
        d = np.array([row[0] for row in s.sizes])
        p = np.array([row[1] for row in s.sizes]) / d ** 3
        return rng.choice(d, n, p=p / p.sum())
    lo, hi = bounds(s)
    out = np.empty(0)
    while len(out) < n:  # truncation by rejection: at most 0.3 % lost at 3 deviations
        k = max(2 * (n - len(out)), 16)
        if s.distribution == "uniform":
            x = rng.uniform(lo, hi, k)
        elif s.distribution == "normal":
            x = rng.normal(s.diameter, s.std, k)
        else:
            x = s.diameter * np.exp(rng.normal(0.0, s.sigma, k))
        out = np.concatenate([out, x[(x >= lo) & (x <= hi)]])
    return out[:n]


def mean_particle_mass(s: Species, density: float) -> float:
    """The mean mass of one particle [kg] (drawn, for the truncated distributions)."""
    d = draw(s, _MEAN_DRAWS, np.random.default_rng(12345)) if s.distribution in (
        "uniform", "normal", "lognormal") else None
    if s.distribution == "single":
        return density * math.pi / 6 * s.diameter ** 3
    if s.distribution == "table":
        sizes = np.array([row[0] for row in s.sizes])
        p = np.array([row[1] for row in s.sizes]) / sizes ** 3
        return density * math.pi / 6 * float((p * sizes ** 3).sum() / p.sum())
    return density * math.pi / 6 * float((d ** 3).mean())


def diameters(s: Species, density: float, rng: np.random.Generator) -> np.ndarray:
    """The species' particles: `count` of them, or as many as make up `mass` (the last
    one kept where that brings the total nearer to it)."""
    if s.count:
        return draw(s, s.count, rng)
    m_one = mean_particle_mass(s, density)
    d = draw(s, int(math.ceil(1.2 * s.mass / m_one)) + 8, rng)
    mass = np.cumsum(density * math.pi / 6 * d ** 3)
    k = int(np.searchsorted(mass, s.mass))  # the first draw that reaches the mass
    if k < len(d) and k > 0 and mass[k] - s.mass > s.mass - mass[k - 1]:
        return d[:k]
    return d[:k + 1]
