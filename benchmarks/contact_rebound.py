"""What the DEM step buys at the contact: the rebound of a head-on impact against the
restitution e the law was given, at dt = t_c/f (part of time_vs_error).

Reference: the linear spring-dashpot's damping is derived from e so that the rebound
of an isolated impact is exactly e (tests/dem_core/test_impacts.py checks it at
t_c/1000); what is left at a coarser step is the integration error, chiefly the
contact's onset and end falling between steps. So each f runs the impact at ten
positions of the onset within a step and keeps the worst and the mean error of the
rebound, for e = 0.1, 0.5 (Table 1) and 0.9. Cost of the choice: the DEM-only step of
the demo's settled 6 mm bed at that dt, as seconds per simulated second (the rebound
itself takes microseconds).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

FRACTIONS = (10.0, 20.0, 50.0)
RESTITUTIONS = (0.1, 0.5, 0.9)
RADIUS, DENSITY, SPEED = 0.003, 1000.0, 0.5


def rebound_error(restitution: float, fraction: float, phase: float) -> float:
    """Relative error of the rebound of two equal spheres meeting at 2 x SPEED, when
    the contact begins `phase` (0-1) of a step after a step's start."""
    from dem_core import ContactLaw, Simulation

    law = ContactLaw(stiffness=1.0e4, restitution=restitution, friction=0.0)
    sim = Simulation(law, gravity=(0.0, 0.0, 0.0))
    mass = DENSITY * 4.0 / 3.0 * np.pi * RADIUS ** 3
    tc = law.contact_time(0.5 * mass)
    sim.dt = tc / fraction
    gap = 2.0 * SPEED * sim.dt * phase
    sim.add_particles([[-RADIUS - gap / 2, 0, 0], [RADIUS + gap / 2, 0, 0]], RADIUS, DENSITY,
                      [[SPEED, 0, 0], [-SPEED, 0, 0]])
    sim.run(3.0 * tc)
    v = sim.velocities
    return float((v[1, 0] - v[0, 0]) / (2.0 * SPEED) / restitution - 1.0)


def bed_seconds(fraction: float, simulated: float) -> float:
    """DEM-only seconds per simulated second of the demo's settled 6 mm bed at t_c/f."""
    from benchmarks.features import CACHE, demo_scene
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import new_simulation, settled_bed

    scene = demo_scene()
    case = Case(0.006, 0.006)
    bed = settled_bed(scene, case, CACHE)
    sim = new_simulation(scene, case)
    sim.add_particles(bed["x"], bed["r"], scene.particles.density)
    sim.set_contact_history(bed["history"])
    sim.dt = sim.contact_time() / fraction
    sim.step(10)  # the list built
    t0 = time.perf_counter()
    sim.run(simulated)
    return (time.perf_counter() - t0) / simulated


def run_contact(quick: bool) -> list[dict]:
    from dem_core import TimeStepWarning

    warnings.simplefilter("ignore", TimeStepWarning)  # t_c/10 is asked for on purpose
    phases = np.linspace(0.05, 0.95, 3 if quick else 10)
    points = []
    for f in FRACTIONS[:1] if quick else FRACTIONS:
        by_e = {}
        for e in RESTITUTIONS:
            errors = [rebound_error(e, f, p) for p in phases]
            by_e[f"e={e:g}"] = dict(worst=max(errors, key=abs), mean=float(np.mean(errors)))
        points.append(dict(sweep="DEM dt", label=f"t_c/{f:g}", settings=dict(dt_fraction=f),
                           seconds=bed_seconds(f, 0.002 if quick else 0.02),
                           rebound=by_e["e=0.5"]["worst"], detail=by_e))
        print(f"  contact t_c/{f:g}: " + ", ".join(
            f"{k} worst {100 * v['worst']:+.2f} % mean {100 * v['mean']:+.2f} %"
            for k, v in by_e.items()) + f"; bed {points[-1]['seconds']:.0f} s per simulated s",
            flush=True)
    return points
