"""Case script for tests/dem_core/test_parallel_dem.py, run serially and under mpiexec:

  collision OUT.npy [hertz] : frictional oblique collisions across the slab boundaries of 2
      and 3 ranks (x = 0.034, 0.051, 0.068 m), and spheres running across them to the
      far walls and back, and stacks sliding across them on the floor (migrating
      with their contact springs), trajectories (positions and spins by id,
      every 10 steps) written to OUT.npy; with "hertz", under a two-material
      Hertz-Mindlin law with EPSD rolling resistance (6 history values per contact,
      materials carried in the ghost and migrant blocks) on walls of a third material;
      with "sorted", the rows sorted in space every 7 steps (sort_every);
  settle : a 6 mm lattice (2,700 spheres) settles for 10^4 steps; prints the count,
      the solid fraction of the bed's core and the migrations;
  lost : the ledger and the slabs' thickness checks (see lost());
  springs : springs given before the first step, as contact_history() holds them.
"""

import json
import sys

import dolfinx_solver  # noqa: F401
import numpy as np
from mpi4py import MPI

from coupling.partition import MeshPartition
from dem_core import ContactLaw
from dem_core.parallel import DistributedSimulation
from fem_gas.mesh_io import box_mesh
from two_materials import TWO_MATERIALS_HERTZ as HERTZ

D = 0.006
BOX = np.array([0.102, 0.204, 0.102])


def simulation(height_cells: int, law: str = "linear") -> DistributedSimulation:
    mesh = box_mesh((BOX[0], BOX[1] * height_cells / 20, BOX[2]), (10, height_cells, 10),
                    comm=MPI.COMM_WORLD, slab_axis=0)
    sim = DistributedSimulation(MeshPartition(mesh),
                                HERTZ if law == "hertz" else ContactLaw(1e4, 0.5, 0.3))
    sim.add_box((0, 0, 0), (BOX[0], BOX[1] * height_cells / 20, BOX[2]))
    return sim


def collision(out: str, law: str = "linear", order: str = "") -> dict:
    sim = simulation(10, law)
    if order == "sorted":
        sim.sort_every = 7
    x, v = [], []
    for k, xb in enumerate((0.034, 0.051, 0.068)):  # a pair meeting on each boundary
        y, z = 0.02 + 0.025 * k, 0.03 + 0.02 * k
        x += [[xb - 0.012, y, z], [xb + 0.011, y + 0.0018, z - 0.001]]
        v += [[0.8, 0.3, 0.1], [-0.9, 0.0, 0.2]]
        x.append([xb - 0.02, 0.08, 0.09 - 0.03 * k])  # runs across, to the far wall and back
        v.append([1.5, 0.0, 0.0])
        # a stack sliding on the floor across the boundary: the pair and the floor
        # contacts keep their springs as both particles migrate
        x += [[xb - 0.008, D / 2, 0.015 + 0.03 * k], [xb - 0.0075, 1.5 * D - 1e-5, 0.015 + 0.03 * k]]
        v += [[0.5, 0.0, 0.05], [0.5, 0.0, 0.05]]
    if law == "hertz":
        sim.add_particles(np.array(x), D / 2, velocities=np.array(v), replicated=True,
                          material=["glass", "polymer"] * (len(x) // 2) + ["glass"] * (len(x) % 2))
    else:
        sim.add_particles(np.array(x), D / 2, 1000.0, np.array(v), replicated=True)
    frames = []
    for _ in range(400):
        sim.step(10)
        positions, spins = sim.gather("positions", "angular_velocities")
        frames.append(np.hstack([positions, spins]))
    if sim.comm.rank == 0:
        np.save(out, np.array(frames))
    return {"migrated": sim.comm.allreduce(sim.migrated), "steps": sim.steps}


def settle() -> dict:
    sim = simulation(20)
    # a loose lattice (gaps of 0.4 mm, jittered) just above the floor: it collapses
    # within the 10^4 steps (0.12 s), a few spheres still moving (up to 0.6 m/s)
    g = np.stack(np.meshgrid(np.arange(15), np.arange(12), np.arange(15), indexing="ij"),
                 -1).reshape(-1, 3)
    rng = np.random.default_rng(3)
    x = 0.0034 + g * [0.0064, 0.0064, 0.0064] + rng.uniform(-2e-4, 2e-4, g.shape)
    sim.add_particles(x, D / 2, 1000.0, replicated=True)
    sim.step(10_000)
    positions, = sim.gather("positions")
    top = np.sort(positions[:, 1])[-100:].mean()
    core = (positions[:, 1] > 2 * D) & (positions[:, 1] < top - 2 * D)
    volume = BOX[0] * BOX[2] * (top - 4 * D)  # the slab between 2 d above the floor and 2 d below the top
    fraction = core.sum() * np.pi / 6 * D ** 3 / volume
    speed = np.linalg.norm(sim.gather("velocities")[0], axis=1).max()
    return {"count": sim.global_count(), "fraction": float(fraction), "steps": sim.steps,
            "max_speed": float(speed),
            "migrated": sim.comm.allreduce(sim.migrated)}


def lost() -> dict:
    """A particle gone missing (the ledger of one rank counts one more than there
    is: a stand-in for a bug that drops a particle) and a sphere whose contact reach
    spans a whole slab: both must stop every rank with a message, where the slab lies
    between two others (3 ranks); on 2 ranks that sphere runs, larger than the cells."""
    sim = simulation(10)
    x = np.array([[0.02, 0.05, 0.05], [0.08, 0.05, 0.05], [0.03, 0.02, 0.03]])
    sim.add_particles(x, D / 2, 1000.0, replicated=True)
    sim.step(10)
    if sim.comm.rank == sim.comm.size - 1:  # the ledger now counts one that is not there
        sim._ledger += (1, float(sim.masses.max(initial=1e-4)))
    errors = {}
    try:
        sim.step(2_000)  # the ledger is checked at the next redistribution
        sim.redistribute()
    except Exception as e:  # noqa: BLE001 (the test reads the message)
        errors["lost"] = f"{type(e).__name__}: {e}"
    big = simulation(10)  # a 40 mm sphere: its contact reach spans a slab of 3-4 cells
    errors["cutoff"] = None
    try:
        big.add_particles(np.array([[0.051, 0.03, 0.05]]), 0.02, 1000.0, replicated=True)
        big.step(10)
    except ValueError as e:
        errors["cutoff"] = str(e)
    return errors


def springs() -> dict:
    """A row of touching spheres across the slab boundaries given springs (one per
    pair, one per floor contact) before any step: the springs contact_history() holds
    on all ranks (each under the rank of its pair's first particle) and their total."""
    from dem_core.contact_history import ContactHistory

    sim = simulation(10)
    n = 16
    # each pressed 30 um into the next and 10 um into the floor: every spring a contact's
    x = np.column_stack([0.004 + 0.995 * D * np.arange(n), np.full(n, D / 2 - 1e-5),
                         np.full(n, 0.05)])
    sim.add_particles(x, D / 2, 1000.0, replicated=True)
    ids = np.arange(n)
    pairs = np.column_stack([ids[:-1], ids[1:]])
    sim.set_contact_history(ContactHistory(
        pairs, np.full((n - 1, sim.history_width), 1e-6), ids, np.full(n, 2, np.int64),
        np.full((n, sim.history_width), 2e-6), np.tile([0.0, 1.0, 0.0], (n, 1))))
    h = sim.contact_history()
    return {"pairs": MPI.COMM_WORLD.allreduce(len(h.pair_ids)),
            "walls": MPI.COMM_WORLD.allreduce(len(h.wall_ids)),
            "spring_sum": MPI.COMM_WORLD.allreduce(float(h.pair_springs.sum()
                                                         + h.wall_springs.sum()))}


if __name__ == "__main__":
    result = {"collision": lambda: collision(*sys.argv[2:5]), "settle": settle,
              "lost": lost, "springs": springs}[sys.argv[1]]()
    if MPI.COMM_WORLD.rank == 0:
        print("RESULT " + json.dumps(result))
