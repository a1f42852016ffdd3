"""What a scene key is (Key: its type, default, unit, meaning and check), the checks
keys use, and how a value is checked against its key (check_value). The tables that
declare the keys are dataclasses: gasgrain.scene_model (the fluidised-bed study's, and
those both kinds of scene share) and gasgrain.bed.model."""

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


#: A key that is one number, or one per inflow.
PER_INFLOW = (float, list)

#: The presets of [scene] study; [cases] keys override them one by one.
PRESETS = {
    "quick": {"resolved": [0.006], "coarse_grain": [[0.004, 0.006]], "inflow": [0.4, 2.0],
              "duration": 0.15, "sample_after": 0.05},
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
