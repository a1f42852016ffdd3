"""A conical spouted bed: a gas jet through the apex of a cone, coupled, on any
number of MPI ranks.

The vessel is meshes.spouted_bed: a cone from a jet of radius r_i at y = 0 widening
to the column radius R at the cone's height, then a cylinder (tetrahedra ~h; the jet
meshed at ~h too, since coupled cells must hold a particle). It is the gas mesh, the
DEM's decomposition (slabs along x) and, by its tagged facets, the particles' walls
(gasgrain.vessel_bed). Spheres of d = 4 mm (Table 1) fill the cone from a lattice
and settle; the jet then blows at 1.3 x the minimum spouting velocity of Mathur and
Gishler (1955), a published correlation for conical-cylindrical beds,

    U_ms = (d / D_c) (D_i / D_c)^(1/3) sqrt(2 g H_b (rho_p - rho_g) / rho_g),

(U_ms superficial over the column, D_c = 2 R, D_i = 2 r_i, H_b the settled bed
height), i.e. a jet speed of U_ms (D_c / D_i)^2 through the meshed jet area.

Physics checks (what defines spouting, at 1.3 U_ms): over the second half of the
run the core within a jet diameter of the axis rises on average while the annulus in
the column sinks, the two differing by more than 0.1 m/s (measured in five runs,
serial and on 2 ranks: core +0.098 to +0.17 m/s, annulus -0.044 to -0.095 m/s, a
difference of 0.19-0.21 m/s; decomposed runs are not bit-reproducible, so the check
leaves room), and the fountain throws particles more than 2 d above the settled bed
(measured: 8-9 cm above it); no particle is lost.

Run: `python demos/spouted_bed.py` (or under `mpiexec -n 2`), `--quick` for the short
version the tests run.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fem_gas.measures import boundary_area
from gasgrain.vessel_bed import RHO_G, RHO_P, G, couple, demo_main, fill, vessel
from meshes import spouted_bed

D = 0.004
R, CONE, H, R_JET, CELL = 0.04, 0.05, 0.2, 0.008, 0.012


def inside(x: np.ndarray, r: float) -> np.ndarray:
    """Centres at least a radius from the cone, column, floor and lid (the cone's wall
    leans, so its normal distance is the radial one times cos(half angle))."""
    slope = (R - R_JET) / CONE
    wall = np.where(x[:, 1] < CONE, R_JET + slope * x[:, 1], R)
    clearance = 1.05 * r * np.where(x[:, 1] < CONE, np.sqrt(1.0 + slope ** 2), 1.0)
    rho = np.hypot(x[:, 0], x[:, 2])
    return (rho < wall - clearance) & (x[:, 1] > 1.05 * r) & (x[:, 1] < H - 1.05 * r)


def gathered(sim, name: str) -> np.ndarray:
    return np.concatenate(sim.comm.allgather(getattr(sim, name)))


def main(quick: bool) -> dict:
    comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(comm.bcast(tmp if comm.rank == 0 else None)) / "spouted.msh"
        gas_mesh, walls = vessel(spouted_bed, path, comm, radius=R, cone_height=CONE,
                                 height=H, inlet_radius=R_JET, h=CELL, inlet_h=CELL / 2)
        comm.Barrier()
    # 1. fill the cone and a little above, settle
    sim = fill(gas_mesh, walls, inside, (-R, 0.0, -R), (R, 0.075, R), D, settle_s=0.2)
    n, top = sim.global_count(), float(np.percentile(gathered(sim, "positions")[:, 1], 99))
    # 2. the jet at 1.3 U_ms
    u_ms = (D / (2 * R)) * (R_JET / R) ** (1 / 3) * np.sqrt(2 * G * top * (RHO_P - RHO_G) / RHO_G)
    jet = 1.3 * u_ms * np.pi * R ** 2 / boundary_area(gas_mesh, "inlet")
    run = couple(sim, gas_mesh, jet)
    duration = 0.2 if quick else 1.0
    steps = int(round(duration / run.gas_dt))
    spout_v, annulus_v, highest = [], [], 0.0
    for step in range(1, steps + 1):
        run.step()
        if step > steps // 2:  # the last half: the spout is open
            x, v = gathered(sim, "positions"), gathered(sim, "velocities")
            rho = np.hypot(x[:, 0], x[:, 2])
            spout = rho < 2 * R_JET
            spout_v.append(v[spout, 1].mean())
            annulus_v.append(v[(rho > 0.5 * R) & (x[:, 1] > CONE), 1].mean())
            highest = max(highest, float(x[:, 1].max()))
    result = {"ranks": comm.size, "n": n, "bed_top": top, "u_ms": float(u_ms), "jet_speed": float(jet),
              "spout_vy": float(np.mean(spout_v)), "annulus_vy": float(np.mean(annulus_v)),
              "highest": highest, "wall_s": time.perf_counter() - t0,
              "migrated": comm.allreduce(sim.migrated)}
    # 3. the checks
    assert sim.global_count() == n, "particles lost"
    assert result["spout_vy"] > 0.0 > result["annulus_vy"], result
    assert result["spout_vy"] - result["annulus_vy"] > 0.1, result
    assert highest > top + 2 * D, result
    return result


if __name__ == "__main__":
    demo_main(main, __doc__)
