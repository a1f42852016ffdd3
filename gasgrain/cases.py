"""The runs of a scene: its cases (a resolved diameter, or a coarse grain of fine
particles in coarse ones) and inflows, and the names and durations of their runs."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Case:
    """One bed: particles of `diameter`, whose drag is that of fine particles of
    `fine_diameter` (equal for a resolved run; s = diameter / fine_diameter)."""

    diameter: float
    fine_diameter: float

    @property
    def scale(self) -> float:
        return self.diameter / self.fine_diameter

    @property
    def coarse(self) -> bool:
        return self.scale > 1.0 + 1e-12

    @property
    def name(self) -> str:
        mm = lambda d: f"{d * 1e3:g}mm"  # noqa: E731
        return f"cg_{mm(self.fine_diameter)}_in_{mm(self.diameter)}" if self.coarse \
            else f"resolved_{mm(self.diameter)}"


def cases_of(scene) -> list[Case]:
    c = scene.cases
    return ([Case(d, d) for d in c.resolved]
            + [Case(coarse, fine) for fine, coarse in c.coarse_grain])


def run_name(case: Case, inflow: float) -> str:
    return f"{case.name}_U{inflow:g}"


def run_duration(scene, inflow: float) -> float:
    """Simulated seconds of the run at `inflow`: cases.duration, one for all or one
    per inflow."""
    d = scene.cases.duration
    return d[scene.cases.inflow.index(inflow)] if isinstance(d, list) else d
