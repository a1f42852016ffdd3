# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

"""A cylindrical fluidised bed in a gmsh cylinder, coupled, on any number of MPI ranks."""

# # A cylindrical fluidised bed, on any number of ranks
#
# The fluidised-bed scene runs in a box; any vessel gmsh can mesh works the same
# way. Here a cylinder: its mesh is the gas mesh, the DEM's domain decomposition
# and, through its tagged facets, the particles' walls. The bed is fluidised and
# its pressure drop compared with its weight.
#
# ```
# python demos/cylinder_bed.py [--quick]
# mpiexec -n 2 python -m mpi4py demos/cylinder_bed.py [--quick]
# ```
#
# `--quick` (1.05 s of gas) takes about 3 min serially and 4 min on 2 ranks
# sharing 2 cores with other work; the full run follows the bed for 2 s (5.5 min
# serially).
# (`python -m mpi4py` makes an exception on one rank stop all of them.) Rank 0
# prints the figures as `RESULT {json}`.
#
# ## The vessel and the bed
#
# `meshes.cylinder_bed` meshes a cylinder of radius $R = 3$ cm and height
# $H = 15$ cm with tetrahedra of about 12 mm, its boundary tagged "inlet" (the
# base: a distributor the gas passes and the particles do not), "walls" and
# "outlet" (a lid for the particles). `gasgrain.vessel_bed.vessel` reads it as the
# gas mesh, cut in slabs along $x$ over the ranks (the DEM's decomposition too),
# and as a triangle surface for the particles.
#
# Spheres of $d = 4$ mm (Table 1: $\rho_p = 1000$ kg/m³, $k = 10^4$ N/m, $e = 0.5$,
# $\mu = 0.1$) are placed on a jittered lattice of pitch $1.1\,d$ up to 7.5 cm,
# wherever their centre is a radius from every wall (`inside` below), and settle
# for 0.25 s without gas (about 2,100 spheres).

# +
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
# -


def inside(x: np.ndarray, r: float) -> np.ndarray:
    """Centres at least a radius (and a little) from the side wall, floor and lid."""
    rho = np.hypot(x[:, 0], x[:, 2])
    return (rho < R - 1.05 * r) & (x[:, 1] > 1.05 * r) & (x[:, 1] < H - 1.05 * r)


# ## The inflow: 1.5 times lift-off
#
# The settled bed's height $H_b$ is twice its particles' mean height (a bed of
# uniform packing from the floor), its void fraction
# $\varepsilon_v = 1 - N \frac{\pi}{6} d^3 / (\pi R^2 H_b)$. The gas enters
# uniformly through the base at 1.5 times the Ergun/Eq. 34 lift-off velocity
# $U_{mf}$ of that bed (`gasgrain.correlations.ergun_liftoff_velocity`), where
# Ergun's packed-bed gradient reaches the bed's buoyant weight per unit height:
#
# $$
# 150 \frac{\eta (1 - \varepsilon_v)^2 U_{mf}}{\varepsilon_v^3 d^2}
# + 1.75 \frac{\rho_g (1 - \varepsilon_v) U_{mf}^2}{\varepsilon_v^3 d}
# = (1 - \varepsilon_v)(\rho_p - \rho_g)\, g .
# $$
#
# ## The measure: does the gas carry the bed?
#
# Once fluidised, the bed's time-mean pressure drop carries its weight (the
# premise of the paper's Eq. 34):
#
# $$
# \left(\bar p_\text{inlet} - \bar p_\text{outlet} - \rho_g g H\right) A = W,
# $$
#
# with $A$ the base's meshed area, the pressures area means over the inlet and
# the outlet, and $\rho_g g H$ the gas column's own weight. The narrow bed (15
# diameters across) slugs: the drop swings between about 0.55 and 1.35 $W/A$ with a
# period of about 0.2 s, so the mean is taken over five swings or more, 0.05-1.05 s
# after the gas is turned on (`--quick`) or 0.2-2 s. Over two swings (0.05-0.45 s)
# it read 0.805, over five 0.880 and over the full run's nine 0.881: two swings
# leave the mean at the mercy of the phase.


def simulate(quick: bool) -> dict:
    comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(comm.bcast(tmp if comm.rank == 0 else None)) / "cylinder.msh"
        gas_mesh, walls = vessel(cylinder_bed, path, comm, radius=R, height=H, h=CELL)
        comm.Barrier()
    # 1. fill and settle: spheres from a loose lattice up to 7.5 cm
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
    duration, start = (1.05, 0.05) if quick else (2.0, 0.2)  # after the gas is on [s]
    samples = []
    for step in range(1, int(round(duration / run.gas_dt)) + 1):
        run.step()
        if step * run.gas_dt > start:
            samples.append(p_in() - p_out() - RHO_G * G * H)
    ratio = float(np.mean(samples)) * area / bed_weight(sim)
    return {"ranks": comm.size, "n": n, "n_end": sim.global_count(), "void": float(void),
            "u_lift": float(u_lift), "plateau_over_weight": ratio, "samples": len(samples),
            "wall_s": time.perf_counter() - t0, "migrated": comm.allreduce(sim.migrated)}


# ## The checks
#
# * The mean pressure drop must carry the bed's weight within 15 %. In the paper's
#   box beds the project accepts 10 %; this column is narrow, and its side wall
#   carries part of the weight by friction (as in Janssen's silo: with the walls'
#   friction of 0.1 and a pressure ratio of 0.4 a static bed of this height and
#   width hangs about 9 % of its weight on the wall), the mean is over five swings
#   only (`--quick`), and the gas cells (12 mm tetrahedra) are three diameters.
#   Measured (`--quick`): 0.880 of the weight serially, 0.875 on 2 ranks; the full
#   run, over 0.2-2 s: 0.881.
# * No particle is lost: every rank's particles add up to the fill's.
# * On several ranks, particles crossed between the ranks' slabs (the
#   decomposition was exercised: 1,434 migrations in the 2-rank `--quick` run).
# * The fill reached its size (more than 1,000 spheres; 2,106 measured).


def check(result: dict) -> None:
    assert result["n_end"] == result["n"], f"particles lost: {result}"
    assert abs(result["plateau_over_weight"] - 1.0) < 0.15, result
    assert result["n"] > 1000, result
    if result["ranks"] > 1:
        assert result["migrated"] > 0, result
    if MPI.COMM_WORLD.rank == 0:
        print(f"checks passed: pressure drop x area = {result['plateau_over_weight']:.3f} x "
              f"bed weight, no particle lost" + (", particles migrated between ranks"
                                                 if result["ranks"] > 1 else ""))


if __name__ == "__main__":
    demo_main(simulate, check, __doc__)
