"""A bed scene's settled bed, kept and reused: one file per everything the settling
depends on (the vessel's mesh and wall roles, gravity, the species and their draw, the
fill, the settling, the contact law and materials), so that a second run of the same
scene (or one that changes only its gas, schedule, probes or run) starts from it.

Every run, cached or not, starts its run phase from the settled bed re-created in a
fresh simulation (positions, ids, contact springs; at rest): a cached and an uncached
run of one scene then compute the same thing."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np
from mpi4py import MPI

from dem_core.contact_history import ContactHistory
from gasgrain import checkpoint
from gasgrain.bed.model import BedScene


def _inputs(scene: BedScene) -> dict:
    """What the settling depends on, but the mesh's own bytes."""
    inputs = {"walls": [(b.group, b.particles) for b in scene.boundaries],
              "gravity": scene.vessel.gravity, "wall_material": scene.vessel.wall_material,
              "species": [dataclasses.asdict(s) for s in scene.species],
              "fill": dataclasses.asdict(scene.fill), "settle": dataclasses.asdict(scene.settle),
              "contact": dataclasses.asdict(scene.contact),
              "materials": [m.as_dict() for m in scene.materials]}
    if scene.fill.method == "file":
        inputs["file"] = hashlib.sha1(Path(scene.fill.file).read_bytes()).hexdigest()
    return inputs


def settled_key(scene: BedScene, mesh: Path) -> str:
    inputs = {**_inputs(scene), "mesh": hashlib.sha1(mesh.read_bytes()).hexdigest()}
    return hashlib.sha1(json.dumps(inputs, sort_keys=True).encode()).hexdigest()[:12]


def same_bed(scene: BedScene) -> str:
    """Equal for two scenes that settle the same bed (before their vessels are meshed:
    the same mesh file or generator and parameters)."""
    vessel = [scene.vessel.mesh, scene.vessel.generator, scene.vessel.parameters]
    return json.dumps({**_inputs(scene), "vessel": vessel}, sort_keys=True)


def capture(sim, comm) -> dict:
    """The settled bed of all ranks, ordered by id: ids, positions and the springs of
    each rank's own particles (collective; every rank gets it)."""
    ids, x = sim.gather("ids", "positions") if comm.size > 1 else (sim.ids.copy(),
                                                                     sim.positions.copy())
    h = sim.contact_history()
    pairs = np.isin(h.pair_ids[:, 0], sim.ids)  # (a ghost's springs are its owner's)
    walls = np.isin(h.wall_ids, sim.ids)
    parts = comm.allgather((h.pair_ids[pairs], h.pair_springs[pairs], h.wall_ids[walls],
                            h.wall_keys[walls], h.wall_springs[walls], h.wall_normals[walls]))
    history = ContactHistory(*(np.concatenate(a) for a in zip(*parts)))
    return {"ids": ids, "x": x, "history": history}


def save(path: Path, bed: dict, record: dict, comm=MPI.COMM_WORLD) -> None:
    if comm.rank == 0:
        h = bed["history"]
        checkpoint.write(path, {"ids": bed["ids"], "x": bed["x"], **{
            f"h_{f}": getattr(h, f) for f in ContactHistory.__dataclass_fields__}}, record)


def load(path: Path) -> tuple[dict, dict]:
    data, record = checkpoint.read(path)
    history = ContactHistory(**{f: data[f"h_{f}"] for f in ContactHistory.__dataclass_fields__})
    return {"ids": data["ids"], "x": data["x"], "history": history}, record
