"""Checkpoint files: named arrays plus a JSON record in one .npz, written atomically
(write a temporary file, flush it to disk, then rename it over the old one), so a run
killed at any moment leaves either the previous checkpoint or the new one, whole."""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

import numpy as np


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: the message names the file and the way out."""


def write(path: Path, arrays: dict[str, np.ndarray], record: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("wb") as fh:
        np.savez(fh, record=np.array(json.dumps(record)), **arrays)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def previous(path: Path) -> Path:
    """Where write_keeping_previous keeps the checkpoint before path's."""
    return path.with_name(path.stem + ".prev" + path.suffix)


def write_keeping_previous(path: Path, arrays: dict[str, np.ndarray], record: dict) -> None:
    """write(), keeping the checkpoint it replaces as previous(path) until the next one.
    Ranks that each write their own checkpoint are not written in one instant: a run
    killed between two ranks' writes leaves them one checkpoint apart, and the previous
    one lets the ahead ranks step back to the checkpoint all of them hold."""
    if path.exists():
        os.replace(path, previous(path))
    write(path, arrays, record)


def read(path: Path) -> tuple[dict[str, np.ndarray], dict]:
    try:
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        record = json.loads(str(arrays.pop("record")))
    except (OSError, ValueError, KeyError, zipfile.BadZipFile) as e:
        raise CheckpointError(f"checkpoint {path} cannot be read ({e}); delete it to start "
                              f"that run afresh") from None
    return arrays, record
