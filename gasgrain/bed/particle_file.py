"""A bed's particles read from a file (fill.method = 'file'): a CSV with columns x, y, z,
diameter and optionally species (names), or a VTK PolyData file (.vtp) with point
arrays `diameter` (or `radius`) and optionally `species` (the index of a [[species]],
from 0), as a bed run writes its particles_*.vtp or ParaView saves one with its data
mode ASCII or binary (uncompressed): a later scene starts from an earlier run's bed;
or a settled bed as the fluidised-bed study keeps it (.npz: centres x, radii r, species
m, and the contact springs, with which the bed starts as it settled)."""

from __future__ import annotations

import base64
import csv
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gasgrain.scene_schema import SceneError

_VTK_TYPES = {"Float32": "<f4", "Float64": "<f8", "Int8": "<i1", "Int16": "<i2",
              "Int32": "<i4", "Int64": "<i8", "UInt8": "<u1", "UInt16": "<u2",
              "UInt32": "<u4", "UInt64": "<u8"}


@dataclass
class ParticleRows:
    x: np.ndarray           # (n, 3) centres [m]
    d: np.ndarray           # (n,) diameters [m]
    species: list | None    # per particle: a name (CSV) or an index (VTP); None: the first
    history: object = None  # the contact springs (dem_core ContactHistory) of an .npz bed


def read(path: Path) -> ParticleRows:
    suffix = path.suffix.lower()
    rows = (_read_vtp(path) if suffix == ".vtp" else _read_npz(path) if suffix == ".npz"
            else _read_csv(path))
    if not (np.all(np.isfinite(rows.x)) and np.all(np.isfinite(rows.d)) and np.all(rows.d > 0)):
        raise SceneError(f"fill.file = {str(path)!r}: positions must be finite and "
                         f"diameters > 0 (m)")
    return rows


def _read_csv(path: Path) -> ParticleRows:
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    need = {"x", "y", "z", "diameter"}
    if not rows or not need <= set(rows[0]):
        raise SceneError(f"fill.file = {str(path)!r}: needs a header with columns x, y, z, "
                         f"diameter [, species] and one row per particle (or give a .vtp)")
    try:
        x = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
        d = np.array([float(r["diameter"]) for r in rows])
    except (TypeError, ValueError) as e:  # (TypeError: a row with fewer columns)
        raise SceneError(f"fill.file = {str(path)!r}: {e}") from None
    return ParticleRows(x, d, [r["species"] for r in rows] if "species" in rows[0] else None)


def _read_vtp(path: Path) -> ParticleRows:
    where = f"fill.file = {str(path)!r}"
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as e:
        raise SceneError(f"{where}: not a VTK XML file ({e})") from None
    piece = root.find("PolyData/Piece")
    if root.tag != "VTKFile" or piece is None:
        raise SceneError(f"{where}: not VTK PolyData (a <VTKFile type=\"PolyData\"> with a Piece)")
    if root.get("compressor"):
        raise SceneError(f"{where}: compressed data ({root.get('compressor')}) is not read; "
                         f"save it uncompressed (ParaView: Save Data, Compressor Type: None)")
    n = int(piece.get("NumberOfPoints", "0"))
    header = "<u8" if root.get("header_type") == "UInt64" else "<u4"

    def values(array) -> np.ndarray:
        name, kind = array.get("Name", "points"), array.get("type", "Float64")
        if kind not in _VTK_TYPES:
            raise SceneError(f"{where}: array {name!r} has type {kind!r}; give numbers")
        form = array.get("format", "ascii")
        text = array.text or ""
        if form == "ascii":
            return np.array(text.split(), dtype=float)
        if form == "binary":
            raw = base64.b64decode("".join(text.split()))
            size = np.dtype(header).itemsize
            count = int(np.frombuffer(raw[:size], header)[0])
            return np.frombuffer(raw[size:size + count], _VTK_TYPES[kind]).astype(float)
        raise SceneError(f"{where}: array {name!r} is stored {form!r}; save it with the data "
                         f"inline (ParaView: Save Data, Data Mode: Ascii or Binary)")

    points = piece.find("Points/DataArray")
    data = {a.get("Name"): a for a in piece.findall("PointData/DataArray")}
    if points is None or not ({"diameter", "radius"} & set(data)):
        raise SceneError(f"{where}: needs its points and a point array 'diameter' or "
                         f"'radius' (m); it has {sorted(data)}")
    try:
        x = values(points).reshape(n, 3)
        d = values(data["diameter"]) if "diameter" in data else 2 * values(data["radius"])
        species = values(data["species"]) if "species" in data else None
    except ValueError as e:  # (a short or malformed array)
        raise SceneError(f"{where}: {e}") from None
    if len(d) != n or (species is not None and len(species) != n):
        raise SceneError(f"{where}: {n} points but {len(d)} sizes"
                         + ("" if species is None else f" and {len(species)} species"))
    if species is not None and not np.all(species == np.round(species)):
        raise SceneError(f"{where}: 'species' must hold [[species]] indices (0, 1, ...)")
    return ParticleRows(x, d, None if species is None else species.astype(int).tolist())


def _read_npz(path: Path) -> ParticleRows:
    from dem_core.contact_history import ContactHistory
    from gasgrain import checkpoint

    try:
        data, _ = checkpoint.read(path)
        fields = ContactHistory.__dataclass_fields__
        history = ContactHistory(**{f: data[f"h_{f}"] for f in fields})
        x, r = np.asarray(data["x"], float), np.asarray(data["r"], float)
        species = data["m"].astype(int).tolist() if "m" in data else None
    except (checkpoint.CheckpointError, KeyError) as e:
        raise SceneError(f"fill.file = {str(path)!r}: not a settled bed (.npz with x, r, m and "
                         f"its contact springs, as the fluidised-bed study keeps them): "
                         f"{str(e)[:200]}") from None
    if x.shape != (len(r), 3):
        raise SceneError(f"fill.file = {str(path)!r}: {len(x)} centres for {len(r)} radii")
    return ParticleRows(x, 2.0 * r, species, history)
