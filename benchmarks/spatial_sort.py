"""What sorting the rows in space buys the DEM (dem_core.spatial_order).

Beds: lattices of 2 mm spheres at a pitch of 0.999 d (every neighbour in contact, the
paper's linear law with friction, in dem_throughput's box), of 11,000, 50,000 and
200,000 particles, their rows shuffled at random (a random packing, or a bed long
mixed by bubbles). Each bed runs --steps steps three ways, one after the other in
this process: rows in lattice order, shuffled, and shuffled then sorted once
(sort_spatially) before the timed steps. Also timed: one sort of the shuffled bed,
with the list build and force evaluation it entails, against one step. Writes
benchmarks/results/spatial_sort.json.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from benchmarks.dem_throughput import BOX_HI, lattice, make_sim

HERE = Path(__file__).resolve().parent
D = 0.002


def timed_steps(x: np.ndarray, steps: int, sort: bool) -> dict:
    sim = make_sim(x, np.zeros_like(x), D)
    sim.step(0)
    out = {}
    if sort:
        t0 = time.perf_counter()
        sim.sort_spatially()
        sim.step(0)  # the list build and forces of the new order
        out["sort_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    return dict(out, wall_s=wall, ns_per_particle_step=1e9 * wall / (len(x) * steps))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--sizes", default="11000,50000,200000")
    args = ap.parse_args()
    rows = []
    for n in (int(s) for s in args.sizes.split(",")):
        x = lattice(n, D, 0.999 * D, BOX_HI[1] - D)
        shuffled = x[np.random.default_rng(3).permutation(n)]
        lattice_order = timed_steps(x, args.steps, sort=False)
        random_order = timed_steps(shuffled, args.steps, sort=False)
        sorted_order = timed_steps(shuffled, args.steps, sort=True)
        row = dict(n=n, steps=args.steps, lattice=lattice_order, shuffled=random_order,
                   sorted=sorted_order,
                   shuffled_over_sorted=random_order["wall_s"] / sorted_order["wall_s"],
                   sorted_over_lattice=sorted_order["wall_s"] / lattice_order["wall_s"],
                   sort_in_steps=sorted_order["sort_s"] / (sorted_order["wall_s"] / args.steps))
        rows.append(row)
        print(f"n = {n}: lattice {lattice_order['ns_per_particle_step']:.1f}, shuffled "
              f"{random_order['ns_per_particle_step']:.1f}, sorted "
              f"{sorted_order['ns_per_particle_step']:.1f} ns per particle-step; "
              f"shuffled / sorted {row['shuffled_over_sorted']:.2f}, a sort costs "
              f"{row['sort_in_steps']:.1f} steps", flush=True)
    out = HERE / "results" / "spatial_sort.json"
    out.write_text(json.dumps(rows, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
