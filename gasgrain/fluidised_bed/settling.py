"""The fluidised-bed study's settling: the box's walls and contact law for a case,
and its bed rain-filled and settled once per case, kept as a checkpoint with the
contact history (every inflow starts from it)."""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import numpy as np

from dem_core import ContactModel, Simulation
from dem_core.contact_history import ContactHistory
from dem_core.insertion import RainFill
from dem_core.packing import measure_packing
from dem_core.parallel import DistributedSimulation
from gasgrain import checkpoint
from gasgrain.cases import Case
from gasgrain.materials import scene_contact_model
from gasgrain.scene_model import StudyScene


def contact_law(scene: StudyScene, case: Case) -> ContactModel:
    """The scene's contact model (Table 1's law without [[materials]]); the linear
    law's k x s^3 for a coarse grain with scale_contacts (Eq. 16, 20: the damping
    follows, as it is derived from e and the mass)."""
    return scene_contact_model(scene, case.scale ** 3 if scene.contact.scale_contacts else 1.0)


def new_simulation(scene: StudyScene, case: Case, partition=None) -> Simulation:
    """The box's walls: six planes, or five with vessel.top = "open" (particles that
    rise out of the box are then removed and counted). With a partition (coupling.
    partition.MeshPartition) the particles are spread over its ranks."""
    kwargs = dict(overlap_limit=scene.contact.overlap_limit,
                  rotation=scene.contact.rotation)
    sim = (Simulation(contact_law(scene, case), **kwargs) if partition is None
           else DistributedSimulation(partition, contact_law(scene, case), **kwargs))
    size = np.asarray(scene.vessel.size, float)
    for axis in range(3):
        e = np.eye(3)[axis]
        sim.add_plane(np.zeros(3), e)  # the walls take the model's wall material
        if axis != 1 or scene.vessel.top == "lid":
            sim.add_plane(size, -e)
    return sim


def dem_dt(scene: StudyScene, sim: Simulation) -> float:
    return sim.default_dt(scene.contact.dt_fraction)


# -- settling, once per particle size ---------------------------------------------------
def settled_path(scene: StudyScene, case: Case, folder: Path) -> Path:
    """Where the settled bed of `case` is kept: one file per diameter and everything
    else the settling depends on (box, fill, density, contact law; it runs at the
    default DEM step, t_c/20)."""
    law = contact_law(scene, case)
    implicit = scene.materials[0]
    pair = law.pair()
    inputs = [scene.vessel.size, scene.vessel.fill_fraction, scene.vessel.top,
              implicit.density, pair["stiffness"], pair["restitution"], pair["friction"]]
    if not scene.contact.rotation:  # (appended only then: older beds keep their keys)
        inputs.append("no rotation")
    c = scene.contact
    if len(scene.materials) > 1 or c.model != "linear" or c.rolling != "none":
        inputs.append({"materials": [m.as_dict() for m in scene.materials],
                       "bed": [scene.particles.materials, scene.particles.fractions],
                       "wall": scene.vessel.wall_material,
                       **{k: getattr(c, k) for k in ("model", "rolling", "pairs",
                                                    "impact_velocity", "rolling_damping")}})
    key = hashlib.sha1(json.dumps(inputs).encode()).hexdigest()[:10]
    return folder / f"settled_{case.diameter * 1e3:g}mm_{key}.npz"


def save_settled(path: Path, bed: dict) -> None:
    """Written atomically (gasgrain.checkpoint): a killed run leaves no half a bed."""
    h = bed["history"]
    checkpoint.write(path, dict(x=bed["x"], r=bed["r"], m=bed["materials"], **{
        f"h_{f}": getattr(h, f) for f in ContactHistory.__dataclass_fields__}), bed["packing"])


def load_settled(path: Path) -> dict:
    data, packing = checkpoint.read(path)
    return {"x": data["x"], "r": data["r"], "packing": packing,
            "materials": data["m"] if "m" in data else np.zeros(len(data["r"]), np.int32),
            "history": ContactHistory(**{f: data[f"h_{f}"]
                                         for f in ContactHistory.__dataclass_fields__})}


def settled_bed(scene: StudyScene, case: Case, folder: Path) -> dict:
    """The settled packing of `case` (positions, radii, contact history, packing
    figures), from `folder` when a run made it before."""
    path = settled_path(scene, case, folder)
    if path.exists():
        return load_settled(path)
    size = np.asarray(scene.vessel.size, float)
    sim = new_simulation(scene, case)
    fill = RainFill(diameter=case.diameter, density=None,
                    target_height=scene.vessel.fill_fraction * size[1],
                    materials=tuple(scene.particles.materials),
                    fractions=tuple(scene.particles.fractions))
    t0 = time.perf_counter()
    fill.run(sim, np.zeros(3), size)
    pk = measure_packing(sim.positions, sim.radii, np.zeros(3), size)
    bed = {"x": sim.positions.copy(), "r": sim.radii.copy(), "history": sim.contact_history(),
           "materials": sim.materials.copy(),
           "packing": dict(n=pk.n, bed=pk.bed, bulk=pk.bulk, height=pk.height,
                           settle_wall_s=time.perf_counter() - t0, settle_time_s=sim.time)}
    save_settled(path, bed)
    return bed
