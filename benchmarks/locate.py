"""Particle -> gas-cell location per coupling step: our incremental C++ tracking
against dolfinx's generic search (bounding-box tree + compute_colliding_cells), on
the same points in the same run.

Scene: the settled dense 3 mm bed of dem_throughput.py (83,000 particles, cached in
benchmarks/work/) in the paper's gas mesh (10 x 30 x 10 hexahedra). Each coupling
step advances the DEM by 50 steps (dt_gas = 50 dt_DEM, about 0.2 ms), then we time
the location of every particle. Writes benchmarks/results/locate.json.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import dolfinx_solver  # noqa: F401
import numpy as np

from benchmarks.dem_throughput import dense_bed, make_sim
from coupling import ParticleLocator
from fem_gas import box_mesh

HERE = Path(__file__).resolve().parent
COUPLING_STEPS, DEM_STEPS_PER_COUPLING = 20, 50


def main() -> None:
    x, v = dense_bed(0.003, 83000, settle_s=0.15)
    sim = make_sim(x, v, 0.003)
    loc = ParticleLocator(box_mesh(cells=(10, 30, 10)))
    t0 = time.perf_counter()
    cells = loc.initial_cells(sim.positions)
    generic = (time.perf_counter() - t0) / len(x)
    ours, walks = [], 0
    for _ in range(COUPLING_STEPS):
        sim.step(DEM_STEPS_PER_COUPLING)
        t0 = time.perf_counter()
        walks += loc.track(sim.positions, cells)
        ours.append((time.perf_counter() - t0) / len(x))
    check = loc.initial_cells(sim.positions)
    agree = float(np.mean(check == cells))
    res = dict(particles=len(x), gas_cells=loc.n_cells, coupling_steps=COUPLING_STEPS,
               dem_steps_per_coupling=DEM_STEPS_PER_COUPLING,
               tracking_us_per_particle_median=1e6 * float(np.median(ours)),
               tracking_us_per_particle_max=1e6 * float(np.max(ours)),
               dolfinx_us_per_particle=1e6 * generic, walks=walks,
               fraction_same_cell_as_dolfinx=agree,
               speedup=generic / float(np.median(ours)))
    print(json.dumps(res, indent=2))
    (HERE / "results" / "locate.json").write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
