"""A scene's materials and contact law: the [[materials]] tables, [contact] and the
bed's composition ([particles] materials, fractions), validated once and turned into
the DEM core's ContactModel.

Without [[materials]] a scene has one material, "default", made of Table 1's keys
([particles] density, [contact] stiffness, restitution, friction): the paper's scenes.
"""

from __future__ import annotations

from dem_core import ContactModel, Material

from gasgrain.scene_schema import MATERIAL_KEYS, SceneError, check_value, short, shown

#: The Table-1 keys that define the one material of a scene without [[materials]].
IMPLICIT_KEYS = {("particles", "density"): "density", ("contact", "stiffness"): "stiffness",
                 ("contact", "restitution"): "restitution", ("contact", "friction"): "friction"}


def validate_materials(raw: dict, out: dict) -> None:
    """out["materials"]: the scene's materials (dicts of MATERIAL_KEYS), from raw's
    [[materials]] or the implicit one; the bed's composition and the wall material
    checked against them, and the contact model built once (its errors are the scene's)."""
    tables = raw.get("materials")
    if tables is None:
        out["materials"] = [{"name": "default", **{field: out[s][k] for (s, k), field
                                                   in IMPLICIT_KEYS.items()}}]
    else:
        if not isinstance(tables, list) or not tables or not all(isinstance(t, dict) for t in tables):
            raise SceneError("materials must be one or more [[materials]] tables")
        given = [f"{s}.{k}" for (s, k) in IMPLICIT_KEYS if k in raw.get(s, {})]
        if given:
            raise SceneError(f"{', '.join(given)} set(s) the one material of a scene without "
                             f"[[materials]]; with [[materials]] set it in each material's table")
        out["materials"] = [_material(k, t) for k, t in enumerate(tables)]
    names = [m["name"] for m in out["materials"]]
    if len(set(names)) != len(names):
        raise SceneError(f"[[materials]] names must be unique, got {shown(names)}")
    p = out["particles"]
    p["materials"] = p["materials"] or names[:1]
    for name in p["materials"] + ([out["vessel"]["wall_material"]] if out["vessel"]["wall_material"] else []):
        if name not in names:
            raise SceneError(f"material {shown(name)} is not defined; the [[materials]] are "
                             f"{shown(names)}")
    if not p["fractions"]:
        p["fractions"] = [1.0 / len(p["materials"])] * len(p["materials"])
    if len(p["fractions"]) != len(p["materials"]):
        raise SceneError(f"particles.fractions = {shown(p['fractions'])} needs one number "
                         f"fraction per particles.materials entry {shown(p['materials'])}")
    c = out["contact"]
    if c["scale_contacts"] and c["model"] != "linear":
        raise SceneError("contact.scale_contacts = true scales the linear law's stiffness; it "
                         "does not apply to contact.model = 'hertz_mindlin'")
    if not c["rotation"] and c["rolling"] != "none":
        raise SceneError(f"contact.rotation = false with contact.rolling = {c['rolling']!r}: a "
                         f"rolling resistance acts on the spin; keep rotation or set rolling = 'none'")
    try:
        contact_model(out)
    except ValueError as e:
        raise SceneError(f"[[materials]] / [contact]: {e}") from None


def _material(k: int, table: dict) -> dict:
    where = f"materials[{k}]"
    for name in table:
        if name not in MATERIAL_KEYS:
            raise SceneError(f"unknown key {where}.{short(name)}; known: {', '.join(MATERIAL_KEYS)}")
    out = {}
    for name, key in MATERIAL_KEYS.items():
        if name in table:
            out[name] = check_value(f"{where}.{name}", key, table[name])
        elif key.default is None and name in ("name", "density"):
            raise SceneError(f"{where} has no {name}: every material needs a name and a "
                             f"density ({MATERIAL_KEYS[name].unit or 'a string'})")
        else:
            out[name] = key.default
    return out


def contact_model(scene: dict, stiffness_scale: float = 1.0) -> ContactModel:
    """The scene's ContactModel; stiffness_scale multiplies the linear law's springs (a
    coarse grain with contact.scale_contacts: k x s^3, Eq. 16, 20)."""
    c = scene["contact"]
    materials = []
    for m in scene["materials"]:
        fields = dict(m)
        for key in ("stiffness", "tangential_stiffness"):
            if fields.get(key) is not None:
                fields[key] = fields[key] * stiffness_scale
        materials.append(Material(**fields))
    pairs = {tuple(p["materials"]): {k: v for k, v in p.items() if k != "materials"}
             for p in c["pairs"]}
    return ContactModel(materials, law=c["model"], rolling=c["rolling"], pairs=pairs,
                        wall_material=scene["vessel"]["wall_material"] or None,
                        impact_velocity=c["impact_velocity"], rolling_damping=c["rolling_damping"])


def bed_density(scene: dict) -> float:
    """The bed's mean particle density [kg/m^3] (number fractions of one diameter, so
    also the volume-weighted mean): what Ergun's lift-off and the bed weight use."""
    by_name = {m["name"]: m["density"] for m in scene["materials"]}
    p = scene["particles"]
    densities = [by_name[name] for name in p["materials"]]
    if len(set(densities)) == 1:
        return densities[0]
    return sum(f * rho for f, rho in zip(p["fractions"], densities)) / sum(p["fractions"])


def as_written(scene: dict) -> dict:
    """A validated scene in the form validate() reads back (a study's scene.json): the
    one material of a scene without [[materials]] as its Table-1 keys, or else the
    [[materials]] tables (without the keys they leave unset) and no Table-1 keys."""
    out = {section: dict(value) if isinstance(value, dict) else value
           for section, value in scene.items()}
    if [m["name"] for m in scene["materials"]] == ["default"] and set(scene["materials"][0]) == {
            "name", *IMPLICIT_KEYS.values()}:
        del out["materials"]
    else:
        out["materials"] = [{k: v for k, v in m.items() if v is not None} for m in scene["materials"]]
        for section, key in IMPLICIT_KEYS:
            out[section].pop(key, None)
    return out
