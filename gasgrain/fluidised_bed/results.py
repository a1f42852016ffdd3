"""What one run of the fluidised-bed study records (RunResult), and its JSON form."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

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


def result_json(r: RunResult) -> dict:
    return dict(asdict(r), mean=r.mean, std=r.std, band_mean=r.band_mean, band_std=r.band_std)


def result_from_json(data: dict) -> RunResult:
    return RunResult(**{k: data[k] for k in RunResult.__dataclass_fields__ if k in data})
