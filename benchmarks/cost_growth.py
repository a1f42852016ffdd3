"""How the cost grows with the problem: DEM time per particle-step and memory per
particle from 10^3 to 3 x 10^5 particles, and gas time per step against unknowns.

DEM scene: 3 mm spheres on a simple cubic lattice at a pitch of one diameter (each
touching its six neighbours, a bed at rest under gravity) in a box of six planes
sized to N (a square footprint, about twice as tall as wide, two diameters of
headroom), Table 1's contact law, dt = t_c/20, skin 0.1 d. Every size is timed over
the same STEPS steps after the same WARMUP untimed ones (list build, the lattice's
first compression), so that each is measured in the same state: the step's cost
follows the contacts per particle, and these change as the lattice starts to move
(a fixed budget of particle-steps per size would time 100 steps of the largest bed
against 30,000 of the smallest, i.e. different states). The sizes are interleaved
`repeats` times, the fastest kept.
Gas: benchmarks/gas_step.py's packed-bed problem on the paper's box at refined
grids, equal order with the lagged LU, each grid in its own serial process.
"""

from __future__ import annotations

import time

import numpy as np

from dem_core import ContactLaw, Simulation

LAW = ContactLaw(stiffness=1.0e4, restitution=0.5, friction=0.1)
D = 0.003
SIZES = (1_000, 3_000, 10_000, 30_000, 100_000, 300_000)
WARMUP, STEPS = 200, 200
GAS_GRIDS = ((4, 12, 4), (6, 18, 6), (10, 30, 10), (14, 42, 14), (20, 60, 20))


def lattice_bed(n: int, d: float = D) -> tuple[np.ndarray, np.ndarray]:
    """n centres on a cubic lattice of pitch d and the box [0, hi] that holds them."""
    side = max(1, int(round((n / 2.0) ** (1.0 / 3.0))))
    layers = -(-n // (side * side))
    i, j, k = np.meshgrid(np.arange(side), np.arange(layers), np.arange(side), indexing="ij")
    x = (np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1)[np.argsort(j.ravel(), kind="stable")]
         [:n] + 0.5) * d
    return x, np.array([side * d, (layers + 2) * d, side * d])


def time_dem(n: int) -> dict:
    x, hi = lattice_bed(n)
    sim = Simulation(LAW, skin=0.1 * D)
    sim.add_box(np.zeros(3), hi)
    sim.add_particles(x, 0.5 * D, 1000.0)
    sim.step(WARMUP)
    steps = STEPS
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    return dict(particles=n, steps=steps, wall_s=wall, s_per_particle_step=wall / (n * steps),
                bytes_per_particle=sim.memory_bytes / n, contacts_per_particle=sim.n_contacts / n,
                neighbor_builds=sim.neighbor_list_builds)


def dem_growth(sizes=SIZES, repeats: int = 3) -> dict:
    runs = {n: [] for n in sizes}
    for _ in range(repeats):
        for n in sizes:
            runs[n].append(time_dem(n))
            r = runs[n][-1]
            print(f"  DEM N = {n:7d}: {1e9 * r['s_per_particle_step']:6.1f} ns/particle-step, "
                  f"{r['bytes_per_particle']:.0f} B/particle ({r['steps']} steps)", flush=True)
    best = [min(runs[n], key=lambda r: r["wall_s"]) for n in sizes]
    per = [r["s_per_particle_step"] for r in best]
    return dict(rows=best, repeats=repeats, max_over_min=max(per) / min(per),
                flat_within_30_percent=max(per) / min(per) <= 1.3)


def gas_growth(grids=GAS_GRIDS) -> list[dict]:
    from benchmarks.gas_step import run_case

    rows = []
    for cells in grids:
        steps = 11 if cells[0] <= 10 else 6
        r = run_case(list(cells), "equal-order", "lagged", 1, steps)
        r.update(cells=list(cells), steps=steps)
        r["s_per_step_per_dof"] = r["step_s"] / r["dofs"]
        rows.append(r)
        print(f"  gas {cells}: {r['dofs']} unknowns, {r['step_s']:.3f} s/step "
              f"({1e6 * r['s_per_step_per_dof']:.2f} us per unknown)", flush=True)
    return rows
