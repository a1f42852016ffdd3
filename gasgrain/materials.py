"""A scene's materials and contact law: the [[materials]] tables, [contact] and the
bed's composition ([particles] materials, fractions), validated once and turned into
the DEM core's ContactModel.

Without [[materials]] a scene has one material, "default", made of Table 1's keys
([particles] density, [contact] stiffness, restitution, friction): the paper's scenes.
"""

from __future__ import annotations

import dataclasses

from dem_core import ContactModel, Material

from gasgrain.scene_model import MaterialTable
from gasgrain.scene_schema import SceneError, shown
from gasgrain.tables import read_table

#: The Table-1 keys that define the one material of a scene without [[materials]].
IMPLICIT_KEYS = {("particles", "density"): "density", ("contact", "stiffness"): "stiffness",
                 ("contact", "restitution"): "restitution", ("contact", "friction"): "friction"}


def implicit_material(scene) -> MaterialTable:
    """The one material of a fluidised-bed scene without [[materials]]: Table 1's keys."""
    return MaterialTable(name="default", **{field: getattr(getattr(scene, section), name)
                                            for (section, name), field in IMPLICIT_KEYS.items()})


def read_materials(raw: dict, implicit: MaterialTable) -> list[MaterialTable]:
    """raw's [[materials]] tables, or else [implicit]; names unique."""
    tables = raw.get("materials")
    if tables is None:
        return [implicit]
    if not isinstance(tables, list) or not tables or not all(isinstance(t, dict) for t in tables):
        raise SceneError("materials must be one or more [[materials]] tables")
    given = [f"{s}.{k}" for (s, k) in IMPLICIT_KEYS
             if isinstance(raw.get(s), dict) and k in raw[s]]
    if given:
        raise SceneError(f"{', '.join(given)} set(s) the one material of a scene without "
                         f"[[materials]]; with [[materials]] set it in each material's table")
    materials = [read_table(MaterialTable, f"materials[{k}]", t) for k, t in enumerate(tables)]
    names = [m.name for m in materials]
    if len(set(names)) != len(names):
        raise SceneError(f"[[materials]] names must be unique, got {shown(names)}")
    return materials


def check_named(materials: list[MaterialTable], names: list[str]) -> None:
    """Every name in `names` is one of the materials'."""
    known = [m.name for m in materials]
    for name in names:
        if name not in known:
            raise SceneError(f"material {shown(name)} is not defined; the [[materials]] are "
                             f"{shown(known)}")


def check_contact(contact, materials: list[MaterialTable], wall_material: str) -> None:
    """The contact model builds (its errors are the scene's) and its options agree."""
    if not contact.rotation and contact.rolling != "none":
        raise SceneError(f"contact.rotation = false with contact.rolling = {contact.rolling!r}: "
                         f"a rolling resistance acts on the spin; keep rotation or set "
                         f"rolling = 'none'")
    try:
        contact_model(contact, materials, wall_material)
    except ValueError as e:
        raise SceneError(f"[[materials]] / [contact]: {e}") from None


def validate_materials(raw: dict, scene) -> None:
    """scene.materials from raw's [[materials]] or the implicit one; the bed's
    composition ([particles] materials, fractions) and the wall material checked against
    them, and the contact model built once."""
    scene.materials = read_materials(raw, implicit_material(scene))
    p = scene.particles
    p.materials = p.materials or [scene.materials[0].name]
    check_named(scene.materials, p.materials + [scene.vessel.wall_material] * bool(
        scene.vessel.wall_material))
    if not p.fractions:
        p.fractions = [1.0 / len(p.materials)] * len(p.materials)
    if len(p.fractions) != len(p.materials):
        raise SceneError(f"particles.fractions = {shown(p.fractions)} needs one number "
                         f"fraction per particles.materials entry {shown(p.materials)}")
    if scene.contact.scale_contacts and scene.contact.model != "linear":
        raise SceneError("contact.scale_contacts = true scales the linear law's stiffness; it "
                         "does not apply to contact.model = 'hertz_mindlin'")
    check_contact(scene.contact, scene.materials, scene.vessel.wall_material)


def contact_model(contact, materials: list[MaterialTable], wall_material: str = "",
                  stiffness_scale: float = 1.0) -> ContactModel:
    """The DEM core's ContactModel of a [contact] table and the materials;
    stiffness_scale multiplies the linear law's springs (a coarse grain with
    contact.scale_contacts: k x s^3, Eq. 16, 20)."""
    laws = []
    for m in materials:
        fields = dataclasses.asdict(m)
        for key in ("stiffness", "tangential_stiffness"):
            if fields[key] is not None:
                fields[key] = fields[key] * stiffness_scale
        laws.append(Material(**fields))
    pairs = {tuple(p["materials"]): {k: v for k, v in p.items() if k != "materials"}
             for p in contact.pairs}
    return ContactModel(laws, law=contact.model, rolling=contact.rolling, pairs=pairs,
                        wall_material=wall_material or None,
                        impact_velocity=contact.impact_velocity,
                        rolling_damping=contact.rolling_damping)


def scene_contact_model(scene, stiffness_scale: float = 1.0) -> ContactModel:
    """contact_model of a fluidised-bed scene."""
    return contact_model(scene.contact, scene.materials, scene.vessel.wall_material,
                         stiffness_scale)


def bed_density(scene) -> float:
    """The bed's mean particle density [kg/m^3] (number fractions of one diameter, so
    also the volume-weighted mean): what Ergun's lift-off and the bed weight use."""
    by_name = {m.name: m.density for m in scene.materials}
    p = scene.particles
    densities = [by_name[name] for name in p.materials]
    if len(set(densities)) == 1:
        return densities[0]
    return sum(f * rho for f, rho in zip(p.fractions, densities)) / sum(p.fractions)


def as_written(scene) -> dict:
    """A validated fluidised-bed scene in the form validate() reads back (a study's
    scene.json): the one material of a scene without [[materials]] as its Table-1 keys,
    or else the [[materials]] tables (without the keys they leave unset) and no Table-1
    keys."""
    out = scene.as_dict()
    if scene.materials == [implicit_material(scene)]:
        del out["materials"]
    else:
        out["materials"] = [{k: v for k, v in m.items() if v is not None} for m in out["materials"]]
        for section, key in IMPLICIT_KEYS:
            out[section].pop(key, None)
    return out
