# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

"""Settling the paper's bed (Table 1, Table 2): a DEM-only run."""

# # Settling the paper's bed
#
# The bed of every fluidised-bed run starts as a settled packing. This DEM-only run
# (no gas at all) fills the paper's box the paper's way and compares the packing
# with its Table 2.
#
# ```
# python demos/settle_bed.py [--diameter 0.006] [--quick] [-o results/settle_bed]
# ```
#
# `--quick` settles 10 mm spheres (about 2,400 of them, ~10 s); the default, 6 mm
# (about 11,000), takes a minute or two. Any of Table 2's diameters (2-6 mm) is
# compared with the paper; 2 mm means ~290,000 particles and hours.
#
# ## The scene
#
# The box is $0.102 \times 0.306 \times 0.102$ m ($y$ up). Lattice layers of spheres
# are created at the top and fall under gravity, one layer each time the previous
# one has fallen a lattice pitch, until the bed would reach two thirds of the
# height (`dem_core.insertion.RainFill`); the bed then comes to rest. Table 1's
# contacts: a linear spring $k = 10^4$ N/m, restitution $e = 0.5$, Coulomb friction
# $\mu = 0.1$, particle density 1000 kg/m³.

# +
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
QUICK_DIAMETER = 0.010    # m: --quick
# -

# ## Packing fractions
#
# Two figures describe the packing (`dem_core.packing`). The bed surface height
# $H$ is the mean, over square columns of side $d$ tiling the cross-section $A$,
# of the top of the highest sphere in the column. Then
#
# $$
# \varepsilon_b = \frac{\sum_i V_i}{A H}, \qquad
# \varepsilon = \frac{\text{solid volume in the interior box}}{\text{its volume}},
# $$
#
# the bulk and the bed packing fractions; the interior box keeps $2d$ from the side
# walls and the base and $2d$ below $H$, away from the looser layers along the
# walls and at the top. $\varepsilon_b$ includes those layers, so
# $\varepsilon_b < \varepsilon$, and $1 - \varepsilon_b$ is the void fraction that
# Ergun's law and the lift-off line (Eq. 33-34) use.


def settle(diameter: float, verbose: bool = True) -> tuple[Simulation, dict]:
    """Rain-fill the paper's box with spheres of `diameter` and let them come to rest;
    returns the simulation and the packing figures."""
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
    result = dict(diameter=diameter, n=pk.n, bed=float(pk.bed), bulk=float(pk.bulk),
                  height=pk.height, simulated_s=sim.time, steps=sim.steps, dt=sim.dt,
                  wall_s=wall)
    return sim, result


def report(sim: Simulation, res: dict, output: Path) -> None:
    ref = TABLE2.get(round(res["diameter"], 6))
    print(f"\n  N = {res['n']}, bed height H = {res['height'] * 1e3:.1f} mm, "
          f"{res['simulated_s']:.2f} s simulated in {res['wall_s']:.1f} s wall")
    print(f"  bed packing fraction  eps   = {res['bed']:.3f}" +
          (f"   (paper {ref[0]:.3f})" if ref else ""))
    print(f"  bulk packing fraction eps_b = {res['bulk']:.3f}" +
          (f"   (paper {ref[1]:.3f}, N = {ref[2]})" if ref else ""))
    output.mkdir(parents=True, exist_ok=True)
    (output / "packing.json").write_text(json.dumps(res, indent=2))
    np.savez(output / "bed.npz", x=sim.positions, r=sim.radii, v=sim.velocities)
    print(f"  wrote {output}/packing.json and bed.npz")


# ## The checks
#
# *Every diameter.* The fill stops when the bed would reach two thirds of the box
# (204 mm); $H$ must be within 5 % of that (measured: $-0.7$ % at 10 mm). The
# bulk fraction must lie below the bed fraction (the wall and top layers are
# looser) and above random loose packing, $\approx 0.55$ for monosized spheres
# (Onoda & Liniger 1990).
#
# *Table 2's diameters (2-6 mm).* $\varepsilon$ and $\varepsilon_b$ within
# $\pm 0.02$ of the paper's, the project's acceptance band; an independent DEM
# code (LIGGGHTS 3.8.0) on this scene gives 0.613 in the interior and 0.572-0.590
# in bulk, depending on the bed-height definition. $N$ depends on the fill's
# stopping rule: within 10 %. Measured at 6 mm: $N$ = 11,172 (paper 10,374),
# $\varepsilon$ = 0.627 (0.619), $\varepsilon_b$ = 0.604 (0.587).
#
# *Other diameters (`--quick`: 10 mm).* Table 2's interior fraction hardly
# depends on $d$ (0.626 at 2 mm, 0.619 at 6 mm): a 10 mm bed, 10 diameters across,
# must still pack to within the same $\pm 0.02$ of the 6 mm value (measured:
# 0.625; $\varepsilon_b$ = 0.588).


def check(res: dict) -> None:
    target = 2.0 / 3.0 * BOX_HI[1]
    assert abs(res["height"] / target - 1.0) < 0.05, res
    assert 0.55 < res["bulk"] < res["bed"], res
    ref = TABLE2.get(round(res["diameter"], 6))
    if ref is not None:
        eps, eps_b, n = ref
        assert abs(res["bed"] - eps) <= 0.02, (res["bed"], eps)
        assert abs(res["bulk"] - eps_b) <= 0.02, (res["bulk"], eps_b)
        assert abs(res["n"] / n - 1.0) <= 0.10, (res["n"], n)
    else:
        assert abs(res["bed"] - TABLE2[0.006][0]) <= 0.02, res["bed"]
    print("checks passed: bed height, eps_b < eps, "
          + ("Table 2 (eps, eps_b, N)" if ref else "eps against Table 2's 6 mm value"))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--diameter", type=float, default=None,
                    help="particle diameter [m] (default 0.006; --quick: 0.010)")
    ap.add_argument("--quick", action="store_true", help="10 mm spheres (tests)")
    ap.add_argument("-o", "--output", type=Path, default=Path("results/settle_bed"))
    args = ap.parse_args()
    d = args.diameter or (QUICK_DIAMETER if args.quick else 0.006)
    print(f"settling {d * 1e3:g} mm particles in the paper's box")
    sim, res = settle(d, verbose=not args.quick)
    report(sim, res, args.output)
    check(res)
    print("RESULT " + json.dumps(res))
