"""Coupled beds in any vessel gmsh can mesh (meshes/), serial or under mpiexec.

The vessel's mesh is both the gas mesh (cut in slabs along x on several ranks, the
DEM's decomposition too) and, through its tagged boundary facets, the particles'
walls: the side "walls", the "inlet" (a distributor grid or a jet's nozzle plate,
which the gas passes and the particles do not) and the "outlet" (a lid for the
particles). Steps of a run:
  1. fill: spheres on a jittered lattice inside the vessel (the caller says where
     "inside, a radius from every wall" is), released and settled without gas;
  2. couple: gas through the inlet at a given speed, out through the outlet,
     no-slip side walls (coupling.CoupledSimulation);
  3. measure: the pressure drop between the inlet and outlet (area means) against
     the bed's weight per inlet-normal cross-section, and the particles' velocities.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Callable

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np
from mpi4py import MPI

from coupling import CoupledSimulation
from coupling.partition import MeshPartition
from dem_core import ContactLaw, TriangleSurface
from dem_core.parallel import DistributedSimulation
from fem_gas import GasProperties, GasSolver, Inlet, Wall
from fem_gas.mesh_io import gmsh_session, read_msh
from gasgrain.correlations import G

#: Table 1 of the paper (contact law; particle and gas properties).
LAW = ContactLaw(stiffness=1e4, restitution=0.5, friction=0.1)
RHO_P, RHO_G, ETA = 1000.0, 1.2, 1.8e-5


def vessel(build: Callable[..., None], path: Path, comm: MPI.Comm = MPI.COMM_WORLD,
           **size) -> tuple:
    """Mesh a meshes/ generator into `path` (on rank 0) and read it as the gas mesh
    (slabs along x) and as the particles' walls (inlet, walls, outlet)."""
    if comm.rank == 0:
        path.parent.mkdir(parents=True, exist_ok=True)
        with gmsh_session():
            build(path=path, **size)
    comm.Barrier()
    return read_msh(path, comm, slab_axis=0), TriangleSurface.from_file(
        path, groups=["inlet", "walls", "outlet"])


def fill(gas_mesh, walls: TriangleSurface, inside: Callable[[np.ndarray, float], np.ndarray],
         lo, hi, d: float, settle_s: float, seed: int = 0, contact=LAW,
         materials=None) -> DistributedSimulation:
    """Spheres of diameter d on a lattice of pitch 1.1 d in the box [lo, hi], kept
    where inside(x, r) (centres a radius r from every wall), settled for settle_s.
    `contact`: a ContactLaw or ContactModel (default Table 1's); `materials`: names the
    lattice's spheres take in turn (default: the model's first, with density RHO_P
    under Table 1's law and each material's own otherwise); the walls take the model's
    wall material."""
    sim = DistributedSimulation(MeshPartition(gas_mesh), contact)
    sim.add_surface(walls)
    pitch = 1.1 * d
    axes = [np.arange(a + 0.5 * pitch, b - 0.5 * pitch, pitch) for a, b in zip(lo, hi)]
    x = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    x += np.random.default_rng(seed).uniform(-0.04, 0.04, x.shape) * d
    x = x[inside(x, 0.5 * d)]
    if materials is None:
        sim.add_particles(x, 0.5 * d, RHO_P, replicated=True)
    else:
        sim.add_particles(x, 0.5 * d, replicated=True,
                          material=[materials[k % len(materials)] for k in range(len(x))])
    sim.run(settle_s)
    return sim


def couple(sim: DistributedSimulation, gas_mesh, inflow: float,
           gas_dt: float = 1e-3) -> CoupledSimulation:
    """The gas entering through "inlet" at `inflow` [m/s] (normal to it, +y)."""
    sim.enable_gas("di_felice", RHO_G, ETA)
    gas = GasSolver(gas_mesh, GasProperties(RHO_G, ETA, (0.0, -G, 0.0)),
                    {"inlet": Inlet((0.0, inflow, 0.0)), "outlet": "outlet",
                     "walls": Wall(weak=True)})
    return CoupledSimulation(sim, gas, gas_dt=gas_dt)


def bed_weight(sim: DistributedSimulation) -> float:
    """Weight of all particles on all ranks [N]."""
    return sim.comm.allreduce(float(sim.masses.sum()) * G)


def demo_main(simulate: Callable[[bool], dict], check: Callable[[dict], None],
              doc: str) -> None:
    """A demo's command line: --quick for the short version; runs `simulate`, asserts
    `check` on its result, and rank 0 prints it as 'RESULT {json}' (what the tests read)."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the short version (tests)")
    result = simulate(ap.parse_args().quick)
    check(result)
    if MPI.COMM_WORLD.rank == 0:
        print("RESULT " + json.dumps(result))
