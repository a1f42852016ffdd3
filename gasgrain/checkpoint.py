"""Checkpoint files: named arrays plus a JSON record in one .npz, written atomically
(write a temporary file, flush it to disk, then rename it over the old one), so a run
killed at any moment leaves either the previous checkpoint or the new one, whole."""

from __future__ import annotations

import json
import os
import re
import zipfile
from pathlib import Path

import numpy as np
from mpi4py import MPI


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


def rank_path(folder: Path, name: str, comm) -> Path:
    """A serial run's checkpoint is <name>.ckpt.npz; a decomposed run keeps one per rank
    (<name>.ckpt.rank<r>of<n>.npz), each with that rank's particles (and gas dofs)."""
    return folder / (f"{name}.ckpt.npz" if comm.size == 1
                     else f"{name}.ckpt.rank{comm.rank}of{comm.size}.npz")


def read_common(folder: Path | None, name: str, comm) -> tuple[dict | None, dict]:
    """(state, record) of run `name`'s checkpoint in `folder` for this rank count, (None,
    {}) if there is none; one written on another number of ranks is refused by name.
    Every rank resumes from the same step: the newest one all ranks hold (a run killed
    between two ranks' writes leaves them one checkpoint apart: write_keeping_previous)."""
    if folder is None:
        return None, {}
    path = rank_path(folder, name, comm)
    held = [p for p in (path, previous(path)) if p.exists()]  # newest first
    if comm.allreduce(int(bool(held)), op=MPI.MIN):
        state, record = read(held[0])
        common = comm.allreduce(_steps(state), op=MPI.MIN)
        if _steps(state) > common and len(held) > 1:
            state, record = read(held[1])
        if not comm.allreduce(int(_steps(state) == common), op=MPI.MIN):
            raise CheckpointError(
                f"the checkpoints of run {name} on its {comm.size} ranks hold no common "
                f"step (this rank's: {held[0]}); delete {name}.ckpt* in {folder} to "
                f"start that run afresh")
        return state, record
    others = sorted(p.name for p in folder.glob(f"{name}.ckpt*.npz")
                    if _ranks_written_on(p.name) != comm.size)
    if others:
        raise CheckpointError(
            f"run {name} was checkpointed on another number of MPI ranks ({others[0]}); "
            f"resume it with that many ranks, or delete its checkpoint files to start "
            f"that run afresh")
    return None, {}


def remove(folder: Path, name: str, comm, keep_last: bool) -> None:
    """Once every rank holds its final checkpoint, the previous ones go (and the last
    too unless keep_last); collective."""
    comm.barrier()
    path = rank_path(folder, name, comm)
    previous(path).unlink(missing_ok=True)
    if not keep_last:
        path.unlink(missing_ok=True)


def _ranks_written_on(checkpoint_name: str) -> int:
    """n of a checkpoint file named as rank_path names it (...rank<r>of<n>...)."""
    found = re.search(r"\.rank\d+of(\d+)\.", checkpoint_name)
    return int(found.group(1)) if found else 1


def _steps(state: dict) -> int:
    """The DEM steps a checkpoint's state has run (dem_core.state.capture)."""
    return int(state["steps"][0])
