"""What one run of the fluidised-bed study records: its samples (RunResult), the
series file they are flushed to as taken, and their JSON form."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class RunResult:
    case: str
    inflow: float
    times: list
    gradients: list       # bed pressure drop per settled height [Pa/m]
    band_gradients: list  # in-bed slope [Pa/m]
    expansion: list       # rise of the particles' mean height, relative
    wall_load: list       # vertical load of the particles on all walls / bed weight
    left: list            # particles that have left through the top (open top)
    kinetic_energy: list  # of the particles [J]
    wall_s: float
    timing: dict          # coupling.loop.LoopTiming and the number of gas steps
    n_particles: int
    # of the particles' centre of mass [m/s]; empty in runs recorded before it was
    rise_velocity: list = field(default_factory=list)

    @property
    def mean(self) -> float:
        return float(np.mean(self.gradients))

    @property
    def std(self) -> float:
        return float(np.std(self.gradients))

    @property
    def band_mean(self) -> float:
        return float(np.mean(self.band_gradients))

    @property
    def band_std(self) -> float:
        return float(np.std(self.band_gradients))


#: The sampled time series, one row per sample, as written to <run>.series.csv.
SERIES = ("times", "gradients", "band_gradients", "expansion", "wall_load", "left",
          "kinetic_energy", "rise_velocity")


class SeriesFile:
    """The samples of one run as CSV, appended and flushed as they are taken, so a
    killed run keeps every sample up to its last one."""

    def __init__(self, path: Path, result: RunResult) -> None:
        # (re)started from a checkpoint: the file holds exactly the checkpoint's samples
        self._fh = path.open("w")
        self._fh.write(",".join(SERIES) + "\n")
        for k in range(len(result.times)):
            self.append(result, k)

    def append(self, result: RunResult, k: int = -1) -> None:
        self._fh.write(",".join(repr(getattr(result, name)[k]) for name in SERIES) + "\n")
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()



def result_json(r: RunResult) -> dict:
    return dict(asdict(r), mean=r.mean, std=r.std, band_mean=r.band_mean, band_std=r.band_std)


def result_from_json(data: dict) -> RunResult:
    return RunResult(**{k: data[k] for k in RunResult.__dataclass_fields__ if k in data})
