"""The scene schema: every key of every section with its type, default, unit, meaning
and check (gasgrain.scene validates a scene file against it)."""

from __future__ import annotations

from dataclasses import dataclass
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
    numbers: bool = True  # a list's items must be numbers (else the check judges them)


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


#: The finest DEM step a scene may ask for: the rebound error, 0.42 (dt/t_c)/e
#: (docs/validation/dem_contact.md), is then 4e-4/e, and a run costs 50x the default's.
DT_FRACTION_MAX = 1000.0


def stable_dt_fraction(v):
    if v > DT_FRACTION_MAX:
        return (f"dt = t_c/{v:g} would cost {v / 20:.3g}x the default's run time; at "
                f"t_c/{DT_FRACTION_MAX:g} the rebound error is already 4e-4/e: use at most "
                f"{DT_FRACTION_MAX:g}")
    return None if v >= DT_FRACTION_MIN else (
        f"dt = t_c/{v:g} is beyond the largest stable DEM step, t_c/{DT_FRACTION_MIN:g} "
        f"(measured: benchmarks/dt_stability.py); use >= 10, 20 is the default")


def coarse_pairs(v):
    for pair in v:
        if not (isinstance(pair, list) and len(pair) == 2 and all(_is_number(x) for x in pair)
                and 0 < pair[0] <= pair[1]):
            return "must be a list of [d_fine, d_coarse] pairs with 0 < d_fine <= d_coarse"
    return None


def names_list(v):
    return None if all(isinstance(x, str) and x for x in v) else "must be a list of material names"


def pair_overrides(v):
    allowed = {"materials", "restitution", "friction", "rolling_friction", "stiffness",
               "tangential_stiffness"}
    for p in v:
        if not (isinstance(p, dict) and isinstance(p.get("materials"), list)
                and len(p["materials"]) == 2 and set(p) <= allowed
                and all(_is_number(p[k]) and p[k] >= 0 for k in p if k != "materials")):
            return ("must be a list of tables {materials = [a, b], key = value}, keys among "
                    f"{sorted(allowed - {'materials'})}, values >= 0")
    return None


PER_INFLOW = (float, list)

SCHEMA: dict[str, dict[str, Key]] = {
    "scene": {
        "kind": Key(str, "fluidised_bed", "", "what the scene runs: 'fluidised_bed' (the paper's "
                    "study, this page) or 'bed' (any vessel and bed: docs/guide/bed_scenes.md)",
                    choices=("fluidised_bed", "bed")),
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
        "wall_material": Key(str, "", "", "material of the walls (a [[materials]] name; '': "
                             "the first material)"),
        "mesh": Key(str, "", "", "a gmsh .msh of the box for the gas, with boundary groups "
                    "'inlet', 'outlet', 'walls' (relative to the scene file); '' meshes the "
                    "box with hexahedra of vessel.cells"),
        "top": Key(str, "lid", "", "the box's top for the particles: 'lid' keeps them in, "
                   "'open' removes and counts those that rise out", choices=("lid", "open")),
    },
    "particles": {
        "density": Key(float, 1000.0, "kg/m^3", "particle density rho_p (without [[materials]])",
                       positive),
        "materials": Key(list, [], "", "the [[materials]] the bed is made of (default: the "
                         "first)", names_list, numbers=False),
        "fractions": Key(list, [], "", "number fraction of each of particles.materials, "
                         "assigned at random as the bed is rained in (default: equal)",
                         positive_list),
    },
    "contact": {
        "model": Key(str, "linear", "", "contact law: 'linear' (spring-dashpot, Eq. 6-7; "
                     "materials set stiffness) or 'hertz_mindlin' (materials set "
                     "youngs_modulus, poisson_ratio)", choices=("linear", "hertz_mindlin")),
        "rolling": Key(str, "none", "", "rolling resistance: 'none', 'constant' (constant "
                       "directional torque mu_r R* F_n) or 'epsd' (elastic-plastic spring-"
                       "dashpot)", choices=("none", "constant", "epsd")),
        "impact_velocity": Key(float, 1.0, "m/s", "hertz_mindlin: the largest impact speed "
                               "expected; the contact time and the DEM step are taken at it",
                               positive),
        "rolling_damping": Key(float, 0.3, "", "epsd: viscous part, fraction of critical",
                               non_negative),
        "pairs": Key(list, [], "", "per-pair values replacing the mixed ones (harmonic "
                     "means), e.g. [{materials = ['glass', 'steel'], restitution = 0.4}]",
                     pair_overrides, numbers=False),
        "stiffness": Key(float, 1.0e4, "N/m", "normal spring k (Eq. 6; without [[materials]])",
                         positive),
        "restitution": Key(float, 0.5, "", "coefficient of restitution e (without "
                           "[[materials]])", restitution),
        "friction": Key(float, 0.1, "", "Coulomb friction mu (Eq. 7; without [[materials]])",
                        non_negative),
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
        "solver": Key(str, "auto", "", "linear solver: 'ilu' (GMRES on block ILU(0), equal "
                      "order only), 'lu' (MUMPS every step), 'lagged_lu' (GMRES on an LU kept "
                      "for refactor_every steps) or 'auto' (ilu for equal order, lagged_lu "
                      "for Taylor-Hood)", choices=("auto", "ilu", "lu", "lagged_lu")),
        "refactor_every": Key(int, 10, "", "steps between factorisations (lagged_lu)", positive),
        "petsc_options": Key(dict, {}, "", "extra PETSc options, e.g. {ksp_rtol = 1e-8}"),
    },
    "cases": {
        "resolved": Key(list, None, "m", "diameters of resolved runs (default: the preset)",
                        positive_numbers),
        "coarse_grain": Key(list, None, "m", "[d_fine, d_coarse] pairs of coarse-grain runs "
                            "(default: the preset)", coarse_pairs, numbers=False),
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

#: Keys of one [[materials]] table (name and density required; a law reads its own).
MATERIAL_KEYS: dict[str, Key] = {
    "name": Key(str, None, "", "the material's name, used by particles.materials, "
                "vessel.wall_material and contact.pairs"),
    "density": Key(float, None, "kg/m^3", "particle density", positive),
    "stiffness": Key(float, None, "N/m", "linear law: normal spring k_n", positive),
    "tangential_stiffness": Key(float, None, "N/m", "linear law: k_t (default k_n)", positive),
    "youngs_modulus": Key(float, None, "Pa", "hertz_mindlin: Young's modulus E", positive),
    "poisson_ratio": Key(float, 0.3, "", "hertz_mindlin: Poisson's ratio nu",
                         lambda v: None if 0 <= v < 0.5 else "must lie in [0, 0.5)"),
    "restitution": Key(float, 0.5, "", "coefficient of restitution e", restitution),
    "friction": Key(float, 0.1, "", "sliding (Coulomb) friction mu", non_negative),
    "rolling_friction": Key(float, 0.0, "", "rolling friction mu_r (torque limit mu_r R* F_n)",
                            non_negative),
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


def short(text: str, limit: int = 60) -> str:
    """`text` shortened to about `limit` characters for an error message."""
    return text if len(text) <= limit else f"{text[:limit - 20]}... ({len(text)} characters)"


def shown(value, limit: int = 60) -> str:
    """repr(value), shortened (a value in an error message)."""
    return short(repr(value), limit)


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def check_value(where: str, key: Key, value):
    if key.kind == PER_INFLOW:
        if _is_number(value):
            value = float(value)
        elif isinstance(value, list) and value and all(_is_number(x) for x in value):
            value = [float(x) for x in value]
        else:
            raise SceneError(f"{where} = {shown(value)}: expected a number or a list of numbers, "
                             f"one per inflow ({key.unit})")
    elif key.kind is float:
        if not _is_number(value):
            raise SceneError(f"{where} = {shown(value)}: expected a number ({key.unit or 'no unit'})")
        value = float(value)
    elif key.kind is int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise SceneError(f"{where} = {shown(value)}: expected a whole number")
    elif key.kind is list:
        if not isinstance(value, list) or (key.numbers and not all(_is_number(x) for x in value)):
            raise SceneError(f"{where} = {shown(value)}: expected a list of numbers")
    elif not isinstance(value, key.kind):
        expected = (" or ".join(map(repr, key.choices)) if key.choices
                    else key.kind.__name__)
        raise SceneError(f"{where} = {shown(value)}: expected {expected}")
    if key.choices and value not in key.choices:
        raise SceneError(f"{where} = {shown(value)}: must be one of {', '.join(map(repr, key.choices))}")
    problem = key.check(value) if key.check else None
    if problem:
        raise SceneError(f"{where} = {shown(value)}: {problem}" + (f" ({key.unit})" if key.unit else ""))
    return value
