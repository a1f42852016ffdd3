"""Scene files: TOML, validated against one schema before any work starts.

A scene is data, never code: it is parsed with tomllib and every value is checked
against SCHEMA (type, unit, allowed range or choices). Errors name the key, the value
and the fix; an unknown key gets a "did you mean". `--set section.key=value` on the
command line overrides a value (parsed as a TOML value) before validation.
docs/guide/scenes.md is generated from SCHEMA (python -m gasgrain.scene > docs/guide/scenes.md).
"""

from __future__ import annotations

import difflib
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable


class SceneError(ValueError):
    """A scene file or an override that cannot be run; the message says why."""


@dataclass(frozen=True)
class Key:
    kind: type | tuple          # float, int, str, bool, list (of numbers), dict, or
                                # PER_INFLOW (one number, or one per inflow)
    default: Any
    unit: str
    doc: str
    check: Callable[[Any], str | None] | None = None   # returns an error or None
    choices: tuple = ()


def positive(v):
    return None if v > 0 else "must be > 0"


def positive_each(v):
    return None if all(x > 0 for x in (v if isinstance(v, list) else [v])) else "must be > 0"


def non_negative(v):
    return None if v >= 0 else "must be >= 0"


def restitution(v):
    return None if 0 < v <= 1 else "must lie in (0, 1]"


def fraction(v):
    return None if 0 < v < 1 else "must lie in (0, 1)"


def positive_list(v):
    return None if len(v) > 0 and all(x > 0 for x in v) else "must be a non-empty list of numbers > 0"


def positive_numbers(v):
    return None if all(x > 0 for x in v) else "must be a list of numbers > 0 (may be empty)"


def three_positive(v):
    return None if len(v) == 3 and all(x > 0 for x in v) else "must be three numbers > 0"


def three_whole(v):
    ok = len(v) == 3 and all(isinstance(x, int) and not isinstance(x, bool) and x > 0 for x in v)
    return None if ok else "must be three whole numbers > 0"


#: The largest stable DEM step measured on the settling bed (benchmarks/dt_stability.py:
#: t_c/3 settles, t_c/2.5 never comes to rest, t_c/2 and above blow up).
DT_FRACTION_MIN = 3.0


def stable_dt_fraction(v):
    return None if v >= DT_FRACTION_MIN else (
        f"dt = t_c/{v:g} is beyond the largest stable DEM step, t_c/{DT_FRACTION_MIN:g} "
        f"(measured: benchmarks/dt_stability.py); use >= 10, 20 is the default")


def coarse_pairs(v):
    for pair in v:
        if not (isinstance(pair, list) and len(pair) == 2 and all(_is_number(x) for x in pair)
                and 0 < pair[0] <= pair[1]):
            return "must be a list of [d_fine, d_coarse] pairs with 0 < d_fine <= d_coarse"
    return None


PER_INFLOW = (float, list)

SCHEMA: dict[str, dict[str, Key]] = {
    "scene": {
        "kind": Key(str, "fluidised_bed", "", "what the scene runs", choices=("fluidised_bed",)),
        "study": Key(str, "demo", "", "preset of cases and inflows: 'demo' (reduced, "
                     "<= 15 min on 2 cores) or 'full' (the paper's whole matrix); keys "
                     "of [cases] override it", choices=("demo", "full")),
    },
    "vessel": {
        "size": Key(list, [0.102, 0.306, 0.102], "m", "box edge lengths x, y (up), z",
                    three_positive),
        "cells": Key(list, [10, 30, 10], "", "gas cells along x, y, z", three_whole),
        "fill_fraction": Key(float, 2.0 / 3.0, "", "rain fill until this fraction of the "
                             "height", fraction),
        "mesh": Key(str, "", "", "a gmsh .msh of the box for the gas, with boundary groups "
                    "'inlet', 'outlet', 'walls' (relative to the scene file); '' meshes the "
                    "box with hexahedra of vessel.cells"),
        "top": Key(str, "lid", "", "the box's top for the particles: 'lid' keeps them in, "
                   "'open' removes and counts those that rise out", choices=("lid", "open")),
    },
    "particles": {
        "density": Key(float, 1000.0, "kg/m^3", "particle density rho_p", positive),
    },
    "contact": {
        "stiffness": Key(float, 1.0e4, "N/m", "normal spring k (Eq. 6)", positive),
        "restitution": Key(float, 0.5, "", "coefficient of restitution e", restitution),
        "friction": Key(float, 0.1, "", "Coulomb friction mu (Eq. 7)", non_negative),
        "rotation": Key(bool, True, "", "with friction, the particles spin (torques "
                        "integrated); false: they slide without rolling (cheaper)"),
        "scale_contacts": Key(bool, False, "", "coarse grain: scale k (and so the damping) "
                              "by kappa = s^3 (Eq. 16, 20); the paper kept them unchanged"),
        "dt_fraction": Key(float, 20.0, "", "DEM time step = t_c / dt_fraction",
                           stable_dt_fraction),
        "overlap_limit": Key(float, 0.25, "", "stability monitor: stop a run whose largest "
                             "overlap exceeds this fraction of a diameter", fraction),
    },
    "gas": {
        "density": Key(float, 1.2, "kg/m^3", "gas density rho_g", positive),
        "viscosity": Key(float, 1.8e-5, "Pa s", "gas viscosity eta", positive),
        "drag": Key(str, "di_felice", "", "drag law", choices=("di_felice", "gidaspow",
                                                               "beetstra")),
        "gas_dt": Key(float, 2.0e-3, "s", "gas time step (rounded to whole DEM steps)",
                      positive),
        "walls": Key(str, "wall", "", "gas condition on the side walls", choices=("wall", "slip")),
        "discretisation": Key(str, "equal-order", "", "gas elements: 'equal-order' (Q1/Q1 "
                              "with PSPG/SUPG) or 'taylor-hood' (Q2/Q1, the fields eps, beta, "
                              "v_s in Q1; ~16x dearer per step on the paper's grid)",
                              choices=("equal-order", "taylor-hood")),
        "pressure_gradient_force": Key(bool, True, "", "apply the pressure-gradient force "
                                       "-V grad p on the particles (Eq. 9)"),
        "hold_forces": Key((bool, str), "auto", "", "true: hold each particle's gas force "
                           "from one coupling to the next instead of re-evaluating the drag "
                           "with its velocity at every DEM step (the same bed errors in the "
                           "paper's bed at ~0.8x the run time, but explicit over gas_dt); "
                           "'auto': held where gas_dt <= 2 % of the particles' drag response "
                           "time at lift-off (all of the paper's beds), re-evaluated elsewhere "
                           "(fine coarse grains)", choices=(True, False, "auto")),
        "filter_length": Key(float, 0.0, "m", "Helmholtz smoothing length of the solid "
                             "fraction; 0: particle-centroid deposition", non_negative),
        "solver": Key(str, "lagged_lu", "", "linear solver: 'lu' (MUMPS every step) or "
                      "'lagged_lu' (GMRES on an LU kept for refactor_every steps)",
                      choices=("lu", "lagged_lu")),
        "refactor_every": Key(int, 10, "", "steps between factorisations (lagged_lu)", positive),
        "petsc_options": Key(dict, {}, "", "extra PETSc options, e.g. {ksp_rtol = 1e-8}"),
    },
    "cases": {
        "resolved": Key(list, None, "m", "diameters of resolved runs (default: the preset)",
                        positive_numbers),
        "coarse_grain": Key(list, None, "m", "[d_fine, d_coarse] pairs of coarse-grain runs "
                            "(default: the preset)", coarse_pairs),
        "inflow": Key(list, None, "m/s", "superficial inflow velocities (default: the preset)",
                      positive_list),
        "duration": Key(PER_INFLOW, None, "s", "simulated time per run: one number, or a "
                        "list with one per inflow (e.g. short packed runs, long fluidised "
                        "ones; default: the preset)", positive_each),
        "sample_after": Key(float, None, "s", "start of the pressure-gradient sampling "
                            "(default: the preset)", non_negative),
    },
    "output": {
        "sample_every": Key(float, 0.01, "s", "pressure-gradient sampling interval", positive),
        "snapshot": Key(bool, True, "", "ParaView files and the cross-section picture at "
                        "the end of each run"),
        "checkpoint_every": Key(float, 0.1, "s", "simulated time between checkpoints of a "
                                "run (one is also written at its end)", positive),
    },
}

#: The presets of [scene] study; [cases] keys override them one by one.
PRESETS = {
    "demo": {"resolved": [0.006], "coarse_grain": [[0.004, 0.006]],
             "inflow": [0.4, 0.8, 1.2, 1.6, 2.0], "duration": 0.4, "sample_after": 0.15},
    "full": {"resolved": [0.006, 0.005, 0.004, 0.003, 0.002],
             "coarse_grain": [[0.004, 0.006], [0.003, 0.006], [0.002, 0.006]],
             "inflow": [round(0.2 * i, 1) for i in range(1, 11)], "duration": 2.0,
             "sample_after": 0.5},
}


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _check_value(where: str, key: Key, value):
    if key.kind == PER_INFLOW:
        if _is_number(value):
            value = float(value)
        elif isinstance(value, list) and value and all(_is_number(x) for x in value):
            value = [float(x) for x in value]
        else:
            raise SceneError(f"{where} = {value!r}: expected a number or a list of numbers, "
                             f"one per inflow ({key.unit})")
    elif key.kind is float:
        if not _is_number(value):
            raise SceneError(f"{where} = {value!r}: expected a number ({key.unit or 'no unit'})")
        value = float(value)
    elif key.kind is int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise SceneError(f"{where} = {value!r}: expected a whole number")
    elif key.kind is list:
        if not isinstance(value, list) or (key.check is not coarse_pairs and
                                           not all(_is_number(x) for x in value)):
            raise SceneError(f"{where} = {value!r}: expected a list of numbers")
    elif not isinstance(value, key.kind):
        expected = (" or ".join(map(repr, key.choices)) if key.choices
                    else key.kind.__name__)
        raise SceneError(f"{where} = {value!r}: expected {expected}")
    if key.choices and value not in key.choices:
        raise SceneError(f"{where} = {value!r}: must be one of {', '.join(map(repr, key.choices))}")
    problem = key.check(value) if key.check else None
    if problem:
        raise SceneError(f"{where} = {value!r}: {problem}" + (f" ({key.unit})" if key.unit else ""))
    return value


def _did_you_mean(name: str, options) -> str:
    close = difflib.get_close_matches(name, list(options), n=1)
    return f"; did you mean '{close[0]}'?" if close else f"; known: {', '.join(sorted(options))}"


def parse_override(text: str) -> tuple[list[str], Any]:
    """'gas.gas_dt=1e-3' -> (['gas', 'gas_dt'], 0.001); a bare key means [scene]."""
    if "=" not in text:
        raise SceneError(f"--set {text!r}: write key=value, e.g. gas.gas_dt=1e-3")
    name, raw = (s.strip() for s in text.split("=", 1))
    path = name.split(".")
    if len(path) == 1:
        path = ["scene"] + path
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word is a string: study=full
    return path, value


def validate(raw: dict) -> dict:
    """Defaults filled in and every value checked; returns {section: {key: value}}."""
    out = {}
    for section in raw:
        if section not in SCHEMA:
            raise SceneError(f"unknown section [{section}]" + _did_you_mean(section, SCHEMA))
        if not isinstance(raw[section], dict):
            raise SceneError(f"[{section}] must be a table of keys")
    for section, keys in SCHEMA.items():
        given = raw.get(section, {})
        for name in given:
            if name not in keys:
                raise SceneError(f"unknown key {section}.{name}" + _did_you_mean(name, keys))
        out[section] = {name: (_check_value(f"{section}.{name}", key, given[name])
                               if name in given else key.default)
                        for name, key in keys.items()}
    preset = PRESETS[out["scene"]["study"]]
    for name, value in out["cases"].items():
        if value is None:
            out["cases"][name] = preset[name]
    cases = out["cases"]
    durations = cases["duration"] if isinstance(cases["duration"], list) else [cases["duration"]]
    if isinstance(cases["duration"], list) and len(durations) != len(cases["inflow"]):
        raise SceneError(f"cases.duration = {cases['duration']} has {len(durations)} entries "
                         f"for {len(cases['inflow'])} inflows {cases['inflow']}: give one per "
                         f"inflow, or a single number for all")
    if cases["sample_after"] >= min(durations):
        raise SceneError(f"cases.sample_after = {cases['sample_after']} must be below "
                         f"cases.duration = {cases['duration']} (s)")
    if not out["cases"]["resolved"] and not out["cases"]["coarse_grain"]:
        raise SceneError("cases.resolved and cases.coarse_grain are both empty: give at "
                         "least one case")
    if not out["vessel"]["mesh"]:
        size, cells = out["vessel"]["size"], out["vessel"]["cells"]
        check_cell_size(min(s / n for s, n in zip(size, cells)), out, "vessel.cells")
    return out


def largest_diameter(scene: dict) -> float:
    c = scene["cases"]
    return max(list(c["resolved"]) + [pair[1] for pair in c["coarse_grain"]])


def check_cell_size(h_min: float, scene: dict, where: str) -> None:
    """Gas cells no smaller than the contact cut-off: centroid deposition puts a whole
    particle into one cell."""
    from dem_core.simulation import SKIN_FRACTION_DEFAULT  # skin / largest diameter

    cutoff = (1.0 + SKIN_FRACTION_DEFAULT) * largest_diameter(scene)
    if h_min < cutoff:
        raise SceneError(f"{where}: the smallest gas cell, {h_min * 1e3:.3g} mm, is below the "
                         f"contact cut-off {cutoff * 1e3:.3g} mm (largest diameter "
                         f"{largest_diameter(scene) * 1e3:.3g} mm + skin); use fewer, larger "
                         f"cells or smaller particles")


def check_mesh(scene: dict, base: Path) -> None:
    """vessel.mesh: readable, with the boundary groups the bed needs, filling the box,
    and cells no smaller than the contact cut-off. Resolves the path against `base`."""
    from meshes.box import BOUNDARY_NAMES

    path = Path(scene["vessel"]["mesh"])
    path = path if path.is_absolute() else base / path
    scene["vessel"]["mesh"] = str(path)
    if not path.is_file():
        raise SceneError(f"vessel.mesh = {str(path)!r}: no such file; give a gmsh .msh "
                         f"(e.g. from meshes.box.box_bed(..., path=...)) or '' for the box grid")
    from fem_gas.mesh_io import read_msh
    try:
        gm = read_msh(path)
    except Exception as e:  # gmsh and dolfinx raise many kinds on a bad file
        raise SceneError(f"vessel.mesh = {str(path)!r} cannot be read as a gmsh mesh "
                         f"({type(e).__name__}: {e})") from None
    missing = sorted(set(BOUNDARY_NAMES) - set(gm.boundaries))
    if missing:
        raise SceneError(f"vessel.mesh = {str(path)!r} has no boundary group {missing}; it has "
                         f"{sorted(gm.boundaries)}; the bed needs {list(BOUNDARY_NAMES)}")
    x = gm.mesh.geometry.x
    size = scene["vessel"]["size"]
    lo, hi = x.min(axis=0), x.max(axis=0)
    if max(abs(lo).max(), abs(hi - size).max()) > 1e-9 * max(size):
        raise SceneError(f"vessel.mesh = {str(path)!r} spans {lo.tolist()} to {hi.tolist()}, "
                         f"not the box [0, 0, 0] to vessel.size = {size} (m)")
    check_cell_size(gm.smallest_edge(), scene, "vessel.mesh")


def load(path: str | Path, overrides: list[str] = ()) -> dict:
    """Read, override and validate a scene file."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SceneError(f"scene file {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as e:
        raise SceneError(f"scene file {path} cannot be read: {e}") from None
    except tomllib.TOMLDecodeError as e:
        raise SceneError(f"scene file {path} is not valid TOML: {e}") from None
    for text in overrides:
        keys, value = parse_override(text)
        if len(keys) != 2:
            raise SceneError(f"--set {text!r}: use section.key=value (sections: "
                             f"{', '.join(SCHEMA)})")
        table = raw.setdefault(keys[0], {})
        if not isinstance(table, dict):
            raise SceneError(f"--set {text!r}: [{keys[0]}] is not a table")
        table[keys[1]] = value
    scene = validate(raw)
    if scene["vessel"]["mesh"]:
        check_mesh(scene, path.parent)
    return scene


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
    lines += ["## Presets (`scene.study`)", ""]
    for name, preset in PRESETS.items():
        lines.append(f"- `{name}`: " + ", ".join(f"{k} = {v}" for k, v in preset.items()))
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(schema_markdown(), end="")
