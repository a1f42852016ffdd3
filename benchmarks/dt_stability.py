"""The largest stable DEM time step: a sweep of dt = t_c / f on the settling scene.

Scene: a box 0.04 x 0.12 x 0.04 m rain-filled with 6 mm spheres to two thirds of its
height (Table 1's contact law: k = 10^4 N/m, e = 0.5, mu = 0.1), as in the paper's
fill, then settled. For each f the run either settles or the stability monitor stops
it (an overlap above 25 % of a diameter). Recorded: the outcome, the largest overlap
seen, the bulk packing fraction of the settled bed (against the t_c/20 default's)
and the wall time. Theory for velocity Verlet on an undamped linear spring: stable
for omega dt < 2, i.e. f > pi/2 ~ 1.57 with t_c = pi/omega; damping (e = 0.5) and
the many-contact bed lower the limit somewhat.
Writes benchmarks/results/dt_stability.json.
"""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path

import numpy as np

from dem_core import ContactLaw, InstabilityError, Simulation, TimeStepWarning
from dem_core.insertion import RainFill
from dem_core.packing import measure_packing

HERE = Path(__file__).resolve().parent
BOX = np.array([0.04, 0.12, 0.04])
FRACTIONS = (50.0, 20.0, 10.0, 5.0, 3.0, 2.5, 2.0, 1.8, 1.7, 1.6, 1.5, 1.4, 1.2)


def settle(fraction: float) -> dict:
    law = ContactLaw(stiffness=1e4, restitution=0.5, friction=0.1)
    mass = 1000.0 * np.pi / 6.0 * 0.006 ** 3
    sim = Simulation(law, dt=law.contact_time(0.5 * mass) / fraction)
    sim.add_box(np.zeros(3), BOX)
    fill = RainFill(diameter=0.006, density=1000.0, target_height=2.0 / 3.0 * BOX[1])
    worst = [0.0]

    def watch(s, filling):
        worst[0] = max(worst[0], s.largest_overlap()[0])

    t0 = time.perf_counter()
    try:
        fill.run(sim, np.zeros(3), BOX, progress=watch)
        pk = measure_packing(sim.positions, sim.radii, np.zeros(3), BOX)
        outcome, bulk = "settled", pk.bulk
    except InstabilityError as e:
        outcome, bulk = f"stopped: {e}", None
    except RuntimeError as e:  # not at rest within max_time: too bouncy to settle
        outcome, bulk = f"did not settle: {e}", None
    return {"dt_fraction": fraction, "dt_over_tc": 1.0 / fraction, "outcome": outcome,
            "stable": outcome == "settled", "largest_overlap": worst[0],
            "positions_finite": bool(np.isfinite(sim.positions).all()), "bulk": bulk,
            "n": sim.n_particles, "steps": sim.steps, "wall_s": time.perf_counter() - t0}


def main() -> None:
    warnings.simplefilter("ignore", TimeStepWarning)  # the sweep goes past t_c/10 on purpose
    rows = []
    for f in FRACTIONS:
        rows.append(settle(f))
        r = rows[-1]
        print(f"dt = t_c/{f:<4g} {r['outcome'][:60]:60s} overlap {100 * r['largest_overlap']:6.2f} % "
              f"bulk {r['bulk'] if r['bulk'] is None else round(r['bulk'], 4)} "
              f"steps {r['steps']} {r['wall_s']:.1f} s", flush=True)
    stable = [r for r in rows if r["stable"]]
    reference = next(r["bulk"] for r in rows if r["dt_fraction"] == 20.0)
    summary = {"largest_stable_dt_over_tc": max(r["dt_over_tc"] for r in stable),
               "reference_bulk_tc20": reference, "runs": rows}
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "dt_stability.json").write_text(json.dumps(summary, indent=1))
    print(f"largest stable dt = {summary['largest_stable_dt_over_tc']:.3g} t_c")


if __name__ == "__main__":
    main()
