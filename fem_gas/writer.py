"""ParaView output of a gas solver's fields (VTX/ADIOS2 files)."""

from __future__ import annotations

from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
from dolfinx.io import VTXWriter


class GasWriter:
    """ParaView output (VTX/ADIOS2): u in u.bp, p and eps in p_eps.bp."""

    def __init__(self, solver, folder: Path) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        comm = solver.mesh.comm
        self._writers = [VTXWriter(comm, folder / "u.bp", [solver.u]),
                         VTXWriter(comm, folder / "p_eps.bp", [solver.p, solver.eps])]
        self._solver = solver

    def write(self) -> None:
        for w in self._writers:
            w.write(self._solver.time)

    def close(self) -> None:
        for w in self._writers:
            w.close()
