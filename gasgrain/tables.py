"""Typed scene tables: a dataclass per TOML table, its fields declared with `key()`
(type, default, unit, meaning, check), read and validated by `read_table`.

One declaration serves three ends: the dataclass a run reads (`scene.vessel.gravity`,
not `scene["vessel"]["gravity"]`), the validation on load (every key checked once,
an unknown key answered with a "did you mean"), and the generated schema page.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
from typing import Any, Callable

from gasgrain.scene_schema import Key, SceneError, check_value, short

#: A required key's default: the table must give it.
REQUIRED = object()


def key(kind, default, unit: str, doc: str, check: Callable | None = None,
        choices: tuple = (), numbers: bool = True) -> Any:
    """A dataclass field described by a scene Key (see gasgrain.scene_schema.Key)."""
    described = Key(kind, None if default is REQUIRED else default, unit, doc, check,
                    choices, numbers)
    meta = {"key": described, "required": default is REQUIRED}
    if default is REQUIRED:
        return dataclasses.field(default=None, metadata=meta)
    if isinstance(default, (list, dict)):
        return dataclasses.field(default_factory=lambda: type(default)(default), metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def keys_of(cls) -> dict[str, Key]:
    return {f.name: f.metadata["key"] for f in dataclasses.fields(cls) if "key" in f.metadata}


def required_of(cls) -> list[str]:
    return [f.name for f in dataclasses.fields(cls) if f.metadata.get("required")]


def did_you_mean(name: str, options) -> str:
    close = difflib.get_close_matches(name, list(options), n=1)
    return f"; did you mean '{close[0]}'?" if close else f"; known: {', '.join(sorted(options))}"


def read_table(cls, where: str, table: Any):
    """cls(**values) from a TOML table: every key known and checked, required ones
    present, the rest at their defaults."""
    if not isinstance(table, dict):
        raise SceneError(f"{where} must be a table of keys (got {short(repr(table))})")
    known = keys_of(cls)
    for name in table:
        if name not in known:
            raise SceneError(f"unknown key {where}.{short(str(name))}" + did_you_mean(name, known))
    for name in required_of(cls):
        if name not in table:
            k = known[name]
            label = where if "[" in where else f"[{where}]"
            raise SceneError(f"{label} has no {name}: give {k.doc}" + (f" ({k.unit})" if k.unit else ""))
    values = {name: check_value(f"{where}.{name}", k, table[name]) if name in table
              else copy.deepcopy(k.default) for name, k in known.items()}
    return cls(**values)


def read_tables(cls, where: str, tables: Any, at_least: int = 0) -> list:
    """A TOML array of tables ([[where]]) as a list of cls."""
    if tables is None:
        tables = []
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise SceneError(f"{where} must be written as [[{where}]] tables")
    if len(tables) < at_least:
        raise SceneError(f"the scene has no [[{where}]] table: give at least {at_least}")
    return [read_table(cls, f"{where}[{k}]", t) for k, t in enumerate(tables)]


def markdown_rows(cls) -> list[str]:
    rows = ["| key | default | unit | meaning |", "|---|---|---|---|"]
    for f in dataclasses.fields(cls):
        if "key" not in f.metadata:
            continue
        k = f.metadata["key"]
        default = "required" if f.metadata["required"] else f"`{k.default!r}`"
        choices = f" One of {', '.join(map(repr, k.choices))}." if k.choices else ""
        rows.append(f"| `{f.name}` | {default} | {k.unit} | {k.doc}.{choices} |")
    return rows
