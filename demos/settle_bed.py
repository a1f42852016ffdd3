"""Settling the paper's bed (Table 1, Table 2): a DEM-only run.

The box 0.102 x 0.306 x 0.102 m (y up) is filled the paper's way: lattice layers of
spheres created at the top fall under gravity until two thirds of the height is
filled; the bed then comes to rest. We print N and the bed and bulk packing fractions
(definitions in dem_core.packing) next to the paper's Table 2 values.

Run: `make demo`, or `python demos/settle_bed.py --diameter 0.006`.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from dem_core import ContactLaw, Simulation
from dem_core.insertion import RainFill
from dem_core.packing import measure_packing
from gasgrain.paper import TABLE2

# Table 1 of the paper
DENSITY = 1000.0          # kg/m^3
STIFFNESS = 1.0e4         # N/m
RESTITUTION = 0.5
FRICTION = 0.1
BOX_LO = np.array([0.0, 0.0, 0.0])
BOX_HI = np.array([0.102, 0.306, 0.102])



def settle(diameter: float, verbose: bool = True) -> tuple[Simulation, dict]:
    sim = Simulation(ContactLaw(stiffness=STIFFNESS, restitution=RESTITUTION,
                                friction=FRICTION))
    sim.add_box(BOX_LO, BOX_HI)
    fill = RainFill(diameter=diameter, density=DENSITY, target_height=2.0 / 3.0 * BOX_HI[1])
    t0 = time.perf_counter()
    last = [0.0]

    def progress(s: Simulation, filling: bool) -> None:
        if verbose and s.time - last[0] >= 0.1:
            last[0] = s.time
            print(f"  t = {s.time:5.2f} s  N = {s.n_particles:6d}  "
                  f"{'filling' if filling else 'settling'}", flush=True)

    fill.run(sim, BOX_LO, BOX_HI, progress)
    wall = time.perf_counter() - t0
    pk = measure_packing(sim.positions, sim.radii, BOX_LO, BOX_HI)
    result = dict(diameter=diameter, n=pk.n, bed=pk.bed, bulk=pk.bulk, height=pk.height,
                  simulated_s=sim.time, steps=sim.steps, dt=sim.dt, wall_s=wall)
    return sim, result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--diameter", type=float, default=0.006, help="particle diameter [m]")
    ap.add_argument("-o", "--output", type=Path, default=Path("results/settle_bed"))
    args = ap.parse_args()
    print(f"settling {args.diameter * 1e3:g} mm particles in the paper's box")
    sim, res = settle(args.diameter)
    ref = TABLE2.get(round(args.diameter, 6))
    print(f"\n  N = {res['n']}, bed height H = {res['height'] * 1e3:.1f} mm, "
          f"{res['simulated_s']:.2f} s simulated in {res['wall_s']:.1f} s wall")
    print(f"  bed packing fraction  eps   = {res['bed']:.3f}" +
          (f"   (paper {ref[0]:.3f})" if ref else ""))
    print(f"  bulk packing fraction eps_b = {res['bulk']:.3f}" +
          (f"   (paper {ref[1]:.3f}, N = {ref[2]})" if ref else ""))
    args.output.mkdir(parents=True, exist_ok=True)
    (args.output / "packing.json").write_text(json.dumps(res, indent=2))
    np.savez(args.output / "bed.npz", x=sim.positions, r=sim.radii, v=sim.velocities)
    print(f"  wrote {args.output}/packing.json and bed.npz")


if __name__ == "__main__":
    main()
