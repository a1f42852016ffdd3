# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

"""A conical spouted bed: a gas jet through a cone's apex, coupled, on any number of MPI ranks."""

# # A conical spouted bed, on any number of ranks
#
# A jet of gas enters through the apex of a cone full of particles. Above a
# minimum jet speed it opens a spout: a fast, dilute core carries particles up,
# a fountain throws them above the bed, and they fall back and sink slowly
# through the surrounding annulus. This demo builds that bed and checks those
# three signatures.
#
# ```
# python demos/spouted_bed.py [--quick]
# mpiexec -n 2 python -m mpi4py demos/spouted_bed.py [--quick]
# ```
#
# `--quick` (0.2 s of jet) takes about 1.3 min serially and 1.5 min on 2 ranks
# sharing 2 cores with other work; the full run blows for 1 s (4.5 min serially).
# Rank 0 prints the
# figures as `RESULT {json}`.
#
# ## The vessel and the bed
#
# `meshes.spouted_bed` meshes a cone widening from a jet of radius
# $r_i = 8$ mm at $y = 0$ to the column radius $R = 4$ cm at the cone's height
# (5 cm), then a cylinder up to 20 cm, with tetrahedra of about 12 mm (the jet is
# meshed at 6 mm, since coupled cells must hold a particle). It is the gas mesh,
# the DEM's decomposition (slabs along $x$) and, by its tagged facets, the
# particles' walls (`gasgrain.vessel_bed`). Spheres of $d = 4$ mm (Table 1) fill
# the cone and a little above from a lattice, and settle for 0.2 s without gas
# (about 2,300 spheres).

# +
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
# -


def inside(x: np.ndarray, r: float) -> np.ndarray:
    """Centres at least a radius from the cone, column, floor and lid (the cone's wall
    leans, so its normal distance is the radial one times cos(half angle))."""
    slope = (R - R_JET) / CONE
    wall = np.where(x[:, 1] < CONE, R_JET + slope * x[:, 1], R)
    clearance = 1.05 * r * np.where(x[:, 1] < CONE, np.sqrt(1.0 + slope ** 2), 1.0)
    rho = np.hypot(x[:, 0], x[:, 2])
    return (rho < wall - clearance) & (x[:, 1] > 1.05 * r) & (x[:, 1] < H - 1.05 * r)


def gathered(sim, name: str) -> np.ndarray:
    """A per-particle array of every rank's particles."""
    return np.concatenate(sim.comm.allgather(getattr(sim, name)))


# ## The jet: 1.3 times the minimum spouting velocity
#
# Mathur and Gishler (1955) correlate the minimum spouting velocity of a
# conical-cylindrical bed, superficial over the column, as
#
# $$
# U_{ms} = \frac{d}{D_c} \left(\frac{D_i}{D_c}\right)^{1/3}
# \sqrt{\frac{2 g H_b (\rho_p - \rho_g)}{\rho_g}},
# $$
#
# with $D_c = 2R$, $D_i = 2 r_i$ and $H_b$ the settled bed's height (its 99th
# height percentile). The jet blows at $1.3\,U_{ms}$, i.e. at a speed of
# $1.3\,U_{ms} \pi R^2 / A_i$ through the meshed jet area $A_i$ (about 31 m/s).
#
# ## The measures
#
# Over the second half of the run, when the spout is open, each gas step records
# the mean vertical velocity of the particles in the core (within a jet diameter
# of the axis), of those in the annulus (beyond half the column radius, above the
# cone), and the highest particle.


def simulate(quick: bool) -> dict:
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
    return {"ranks": comm.size, "n": n, "n_end": sim.global_count(), "bed_top": top,
            "u_ms": float(u_ms), "jet_speed": float(jet),
            "spout_vy": float(np.mean(spout_v)), "annulus_vy": float(np.mean(annulus_v)),
            "highest": highest, "wall_s": time.perf_counter() - t0,
            "migrated": comm.allreduce(sim.migrated)}


# ## The checks
#
# What defines spouting, at $1.3\,U_{ms}$:
#
# * the core rises on average while the annulus sinks, the two differing by more
#   than 0.1 m/s. Measured (`--quick`) in seven runs, serial and on 2 ranks: core
#   +0.098 to +0.17 m/s, annulus $-0.044$ to $-0.096$ m/s, a difference of
#   0.19-0.21 m/s; the full run, over 0.5-1 s: core +0.11 m/s, annulus
#   $-0.060$ m/s. Decomposed runs are not bit-reproducible, so the check leaves
#   room;
# * the fountain throws particles more than $2d$ above the settled bed (measured:
#   8-9.5 cm above it in `--quick`, 7.6 cm in the full run; bed top 5.6 cm);
# * no particle is lost; on several ranks, particles migrated between the ranks'
#   slabs; the fill reached its size (more than 1,000 spheres; 2,326 measured).


def check(result: dict) -> None:
    assert result["n_end"] == result["n"], f"particles lost: {result}"
    assert result["spout_vy"] > 0.0 > result["annulus_vy"], result
    assert result["spout_vy"] - result["annulus_vy"] > 0.1, result
    assert result["highest"] > result["bed_top"] + 2 * D, result
    assert result["n"] > 1000, result
    if result["ranks"] > 1:
        assert result["migrated"] > 0, result
    if MPI.COMM_WORLD.rank == 0:
        print(f"checks passed: core {result['spout_vy']:+.3f} m/s, annulus "
              f"{result['annulus_vy']:+.3f} m/s, fountain "
              f"{100 * (result['highest'] - result['bed_top']):.1f} cm above the bed, "
              f"no particle lost" + (", particles migrated between ranks"
                                     if result["ranks"] > 1 else ""))


if __name__ == "__main__":
    demo_main(simulate, check, __doc__)
