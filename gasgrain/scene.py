"""Scene files: TOML, validated against one schema before any work starts.

A scene is data, never code: it is parsed with tomllib and every value is checked
against its key (type, unit, allowed range or choices), declared once in the scene's
typed tables (gasgrain.scene_model), into which it is read. Errors
name the key, the value and the fix; an unknown key gets a "did you mean".
`--set section.key=value` on the command line overrides a value (parsed as a TOML
value) before validation. docs/guide/scenes.md is generated from SCHEMA
(python -m gasgrain.scene > docs/guide/scenes.md).
"""

from __future__ import annotations

import copy
import difflib
import tomllib
from pathlib import Path
from typing import Any

from gasgrain.scene_checks import (check_cell_size, check_finite, check_gas_solver,
                                   check_petsc_options, check_runs_distinct, check_scale)
from gasgrain.scene_model import MATERIAL_KEYS, SCHEMA, SECTIONS, StudyScene
from gasgrain.scene_schema import (DT_FRACTION_MIN, PRESETS, SceneError,  # noqa: F401
                                   check_value, short, shown)

#: A scene is a few kB of TOML: anything far larger is not one, and parsing and echoing
#: it would take long.
MAX_SCENE_BYTES = 1_000_000
MAX_OVERRIDE_CHARS = 10_000


def _did_you_mean(name: str, options) -> str:
    if name in SCHEMA:
        return f"; [{name}] is a section of its own: write its keys under [{name}]"
    home = [s for s, keys in SCHEMA.items() if name in keys and keys is not options]
    if home:
        return f"; {name} is a key of [{home[0]}]: move it there"
    close = difflib.get_close_matches(name, list(options), n=1)
    return f"; did you mean '{close[0]}'?" if close else f"; known: {', '.join(sorted(options))}"


def parse_override(text: str) -> tuple[list[str], Any]:
    """'gas.gas_dt=1e-3' -> (['gas', 'gas_dt'], 0.001); a bare key means [scene]."""
    if len(text) > MAX_OVERRIDE_CHARS:
        raise SceneError(f"--set {shown(text)}: longer than {MAX_OVERRIDE_CHARS} characters; "
                         f"put long values in the scene file")
    if "=" not in text:
        raise SceneError(f"--set {shown(text)}: write key=value, e.g. gas.gas_dt=1e-3")
    name, raw = (s.strip() for s in text.split("=", 1))
    path = name.split(".")
    if not all(path):
        raise SceneError(f"--set {shown(text)}: write key=value with a key such as "
                         f"gas.gas_dt or study")
    if len(path) == 1:
        path = ["scene"] + path
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word is a string: study=full
    except RecursionError:
        raise SceneError(f"--set {shown(text)}: nested deeper than any scene value") from None
    return path, value


def validate(raw: dict) -> StudyScene:
    """Defaults filled in and every value checked, once: the typed scene a run reads."""
    from gasgrain.materials import validate_materials

    check_finite(raw)
    for section in raw:
        if section == "materials":
            continue  # [[materials]]: an array of tables, checked by validate_materials
        if section not in SCHEMA:
            raise SceneError(f"unknown section [{short(section)}]" + _did_you_mean(section, SCHEMA))
        if not isinstance(raw[section], dict):
            raise SceneError(f"[{section}] must be a table of keys")
    values = {}
    for section, keys in SCHEMA.items():
        given = raw.get(section, {})
        for name in given:
            if name not in keys:
                raise SceneError(f"unknown key {section}.{short(name)}" + _did_you_mean(name, keys))
        values[section] = {name: (check_value(f"{section}.{name}", key, given[name])
                                  if name in given else copy.deepcopy(key.default))
                           for name, key in keys.items()}
    if values["scene"]["quick"]:
        values["scene"]["study"] = "quick"
    preset = PRESETS[values["scene"]["study"]]
    for name, value in values["cases"].items():
        if value is None:
            values["cases"][name] = copy.deepcopy(preset[name])
    scene = StudyScene(**{section: SECTIONS[section](**v) for section, v in values.items()})
    cases = scene.cases
    durations = cases.duration if isinstance(cases.duration, list) else [cases.duration]
    if isinstance(cases.duration, list) and len(durations) != len(cases.inflow):
        raise SceneError(f"cases.duration = {shown(cases.duration)} has {len(durations)} entries "
                         f"for {len(cases.inflow)} inflows {shown(cases.inflow)}: give one per "
                         f"inflow, or a single number for all")
    if cases.sample_after >= min(durations):
        raise SceneError(f"cases.sample_after = {cases.sample_after} must be below "
                         f"cases.duration = {shown(cases.duration)} (s)")
    if not cases.resolved and not cases.coarse_grain:
        raise SceneError("cases.resolved and cases.coarse_grain are both empty: give at "
                         "least one case")
    check_gas_solver(scene.gas)
    validate_materials(raw, scene)
    check_runs_distinct(scene)
    check_scale(scene)
    if not scene.vessel.mesh:
        size, cells = scene.vessel.size, scene.vessel.cells
        check_cells(min(s / n for s, n in zip(size, cells)), scene, "vessel.cells")
    check_petsc_options(scene.gas)
    return scene


def largest_diameter(scene: StudyScene) -> float:
    c = scene.cases
    return max(list(c.resolved) + [pair[1] for pair in c.coarse_grain])


def check_cells(h_min: float, scene: StudyScene, where: str) -> None:
    d = largest_diameter(scene)
    check_cell_size(h_min, d, scene.gas.smoothing_length(d), where)


def check_mesh(scene: StudyScene, base: Path) -> None:
    """vessel.mesh: readable, with the boundary groups the bed needs and no others,
    filling the box,
    and cells no smaller than the contact cut-off. Resolves the path against `base`."""
    from meshes.box import BOUNDARY_NAMES

    path = Path(scene.vessel.mesh)
    path = path if path.is_absolute() else base / path
    scene.vessel.mesh = str(path)
    if not path.is_file():
        raise SceneError(f"vessel.mesh = {str(path)!r}: no such file; give a gmsh .msh "
                         f"(e.g. from meshes.box.box_bed(..., path=...)) or '' for the box grid")
    from fem_gas.mesh_io import read_msh
    try:
        gm = read_msh(path)
    except Exception as e:  # gmsh and dolfinx raise many kinds on a bad file
        raise SceneError(f"vessel.mesh = {str(path)!r} cannot be read as a gmsh mesh "
                         f"({type(e).__name__}: {e})") from None
    if gm.mesh.geometry.dim != 3:
        raise SceneError(f"vessel.mesh = {str(path)!r} is a {gm.mesh.geometry.dim}D mesh; a "
                         f"bed's particles move in 3D: give a 3D (volume) mesh")
    missing = sorted(set(BOUNDARY_NAMES) - set(gm.boundaries))
    if missing:
        raise SceneError(f"vessel.mesh = {str(path)!r} has no boundary group {missing}; it has "
                         f"{sorted(gm.boundaries)}; the bed needs {list(BOUNDARY_NAMES)}")
    extra = sorted(set(gm.boundaries) - set(BOUNDARY_NAMES))
    if extra:
        raise SceneError(f"vessel.mesh = {str(path)!r} has boundary group(s) {extra} that the "
                         f"bed has no condition for; its boundary groups must be "
                         f"{list(BOUNDARY_NAMES)} (merge the others into 'walls')")
    x = gm.mesh.geometry.x
    size = scene.vessel.size
    lo, hi = x.min(axis=0), x.max(axis=0)
    if max(abs(lo).max(), abs(hi - size).max()) > 1e-9 * max(size):
        raise SceneError(f"vessel.mesh = {str(path)!r} spans {lo.tolist()} to {hi.tolist()}, "
                         f"not the box [0, 0, 0] to vessel.size = {size} (m)")
    check_cells(gm.smallest_edge(), scene, "vessel.mesh")


def load(path: str | Path, overrides: list[str] = ()):
    """Read, override and validate a scene file: a gasgrain.scene_model.StudyScene for
    the fluidised-bed study, a gasgrain.bed.model.BedScene for kind = "bed" (a
    gasgrain.bed.sweep.BedSweep with [sweep])."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_SCENE_BYTES:
            raise SceneError(f"scene file {path} is {path.stat().st_size / 1e6:.1f} MB; a scene "
                             f"is a few kB of TOML (at most {MAX_SCENE_BYTES / 1e6:g} MB)")
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SceneError(f"scene file {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as e:
        raise SceneError(f"scene file {path} cannot be read: {e}") from None
    except tomllib.TOMLDecodeError as e:
        raise SceneError(f"scene file {path} is not valid TOML: {e}") from None
    except RecursionError:
        raise SceneError(f"scene file {path} nests arrays or tables deeper than any scene "
                         f"value (a scene's values are at most a list of lists)") from None
    overridden = apply_overrides(copy.deepcopy(raw), overrides)
    if isinstance(overridden.get("scene"), dict) and overridden["scene"].get("kind") == "bed":
        from gasgrain.bed.scene import quick_applied, read_bed_scene

        raw = apply_overrides(quick_applied(raw, overridden), overrides)  # --set wins
        if "sweep" in raw or "study" in raw:
            from gasgrain.bed.sweep import BedSweep

            return BedSweep.from_raw(raw, path)
        # an absolute base, kept in scene.json: a run resumes from any folder
        bed = read_bed_scene(raw, path.parent.resolve())
        bed.scene.name = bed.scene.name or path.stem
        return bed
    scene = validate(overridden)
    if scene.vessel.mesh:
        check_mesh(scene, path.parent.resolve())
    return scene


def apply_overrides(raw: dict, overrides: list[str]) -> dict:
    """raw with each --set section.key=value written in (raw itself, changed)."""
    for text in overrides:
        keys, value = parse_override(text)
        nested = len(keys) == 3 and (keys[:2] in (["gas", "petsc_options"],
                                                   ["vessel", "parameters"]) or keys[1].isdigit())
        if len(keys) != 2 and not nested:
            raise SceneError(f"--set {shown(text)}: use section.key=value (sections: "
                             f"{', '.join(SCHEMA)}; or gas.petsc_options.NAME=value; in a bed "
                             f"scene, species.K.key=value for the K-th [[species]], from 0, "
                             f"and vessel.parameters.NAME=value for one of the generator's)")
        set_path(raw, keys, value, f"--set {shown(text)}")
    return raw


def set_path(raw: dict, keys: list[str], value, where: str) -> None:
    """raw[keys[0]][keys[1]]... = value; a digit key picks an entry of an array of
    tables ([[species]] 0, 1, ...)."""
    table = raw
    for key in keys[:-1]:
        if isinstance(table, list):  # an array of tables: [[species]] ...
            if not key.isdigit() or int(key) >= len(table):
                raise SceneError(f"{where}: {key} is not an entry of the scene's {len(table)} "
                                 f"tables there (count from 0)")
            table = table[int(key)]
        else:
            table = table.setdefault(key, {})
        if not isinstance(table, (dict, list)) or (isinstance(table, list) and key == keys[-2]):
            raise SceneError(f"{where}: {key} is not a table")
    table[keys[-1]] = value


def schema_markdown() -> str:
    lines = ["# Scene files", "", "Generated from `gasgrain.scene.SCHEMA` "
             "(`python -m gasgrain.scene > docs/guide/scenes.md`).", ""]
    for section, keys in SCHEMA.items():
        lines += [f"## [{section}]", "", "| key | default | unit | meaning |",
                  "|---|---|---|---|"]
        for name, key in keys.items():
            default = "preset" if key.default is None else repr(key.default)
            choices = f" One of {', '.join(map(repr, key.choices))}." if key.choices else ""
            lines.append(f"| `{name}` | `{default}` | {key.unit} | {key.doc}.{choices} |")
        lines.append("")
    lines += ["## [[materials]]", "", "One table per material (TOML array of tables); "
              "without any, the scene has one material, `default`, made of `particles.density`, "
              "`contact.stiffness`, `contact.restitution` and `contact.friction`.", "",
              "| key | default | unit | meaning |", "|---|---|---|---|"]
    for name, key in MATERIAL_KEYS.items():
        default = "required" if name in ("name", "density") else repr(key.default)
        lines.append(f"| `{name}` | `{default}` | {key.unit} | {key.doc}. |")
    lines += ["", "## Presets (`scene.study`)", ""]
    for name, preset in PRESETS.items():
        lines.append(f"- `{name}`: " + ", ".join(f"{k} = {v}" for k, v in preset.items()))
    return "\n".join(lines + bed_schema_lines()) + "\n"


def bed_schema_lines() -> list[str]:
    """The tables of a kind = "bed" scene (docs/guide/bed_scenes.md explains them)."""
    from gasgrain.bed.model import TABLES
    from gasgrain.tables import markdown_rows

    lines = ["", "# Bed scenes (`kind = \"bed\"`)", "",
             "Any vessel, bed and schedule; `[[materials]]` as above, `[gas]` optional (without "
             "it the scene runs DEM only), `[quick]` a table laid over the scene's values by "
             "`--set quick=true`. A guide with examples: `bed_scenes.md`.", ""]
    for name, cls in TABLES.items():
        lines += [f"## {name if name.startswith('[[') else f'[{name}]'}", ""]
        lines += markdown_rows(cls) + [""]
    return lines


if __name__ == "__main__":
    print(schema_markdown(), end="")
