"""A cylindrical fluidised bed: gas through the bottom of a gmsh cylinder, coupled,
on any number of MPI ranks.

The vessel is meshes.cylinder_bed (radius R, height H, tetrahedra ~h): the gas mesh,
the DEM's decomposition (slabs along x) and, by its tagged facets, the particles'
walls (gasgrain.vessel_bed). Spheres of d = 4 mm (Table 1 of the paper) fill it from
a lattice and settle; gas then enters uniformly through the base at 1.5 x the
Ergun/Eq. 34 lift-off velocity of the settled bed (gasgrain.correlations).

Physics check (the paper's Eq. 34 premise): once fluidised, the bed's time-mean
pressure drop carries its weight,

    (p_inlet - p_outlet - rho_g g H) A = W,

with A the base's meshed area. Measured: 0.87 (serial) and 0.86 (2 ranks) of the
weight in the quick run: the side wall of the narrow column carries the rest (its
friction, as in Janssen's silo). The narrow bed (15 diameters across) slugs: the drop
swings between ~0.7 and ~1.35 W/A with a period of ~0.2 s, so the mean is taken over
whole swings, 0.05-0.45 s after the gas is turned on (--quick) or 0.2-2 s. The paper's
box beds reached it within 10 % (the demo's 6 mm box bed: +6.8 %); here within 15 %
(two swings, 12 mm tetrahedra for 4 mm spheres).

Run: `python demos/cylinder_bed.py` (or under `mpiexec -n 2`), `--quick` for the
short version the tests run.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fem_gas.measures import boundary_area, boundary_mean
from gasgrain.correlations import ergun_liftoff_velocity
from gasgrain.vessel_bed import (ETA, G, RHO_G, RHO_P, bed_weight, couple, demo_main, fill,
                                  vessel)
from meshes import cylinder_bed

D = 0.004
R, H, CELL = 0.03, 0.15, 0.012


def inside(x: np.ndarray, r: float) -> np.ndarray:
    """Centres at least a radius (and a little) from the side wall, floor and lid."""
    rho = np.hypot(x[:, 0], x[:, 2])
    return (rho < R - 1.05 * r) & (x[:, 1] > 1.05 * r) & (x[:, 1] < H - 1.05 * r)


def main(quick: bool) -> dict:
    comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(comm.bcast(tmp if comm.rank == 0 else None)) / "cylinder.msh"
        gas_mesh, walls = vessel(cylinder_bed, path, comm, radius=R, height=H, h=CELL)
        comm.Barrier()
    # 1. fill and settle: ~2,000 spheres from a loose lattice up to 7.5 cm
    sim = fill(gas_mesh, walls, inside, (-R, 0.0, -R), (R, 0.075, R), D, settle_s=0.25)
    y = np.concatenate(comm.allgather(sim.positions[:, 1]))
    n = len(y)
    height = 2.0 * y.mean()  # a bed of uniform packing from the floor: mean = H / 2
    void = 1.0 - n * np.pi / 6 * D ** 3 / (np.pi * R ** 2 * height)
    u_lift = ergun_liftoff_velocity(void, D, RHO_P, RHO_G, ETA)
    # 2. fluidise at 1.5 x lift-off
    run = couple(sim, gas_mesh, 1.5 * u_lift)
    p_in, p_out = boundary_mean(run.gas, "inlet"), boundary_mean(run.gas, "outlet")
    area = boundary_area(gas_mesh, "inlet")
    duration, start = (0.45, 0.05) if quick else (2.0, 0.2)  # after the gas is on [s]
    samples = []
    for step in range(1, int(round(duration / run.gas_dt)) + 1):
        run.step()
        if step * run.gas_dt > start:
            samples.append(p_in() - p_out() - RHO_G * G * H)
    ratio = float(np.mean(samples)) * area / bed_weight(sim)
    # 3. the checks
    assert sim.global_count() == n, "particles lost"
    assert abs(ratio - 1.0) < 0.15, f"fluidised pressure drop / bed weight = {ratio:.3f}"
    return {"ranks": comm.size, "n": n, "void": float(void), "u_lift": float(u_lift),
            "plateau_over_weight": ratio, "samples": len(samples),
            "wall_s": time.perf_counter() - t0, "migrated": comm.allreduce(sim.migrated)}


if __name__ == "__main__":
    demo_main(main, __doc__)
