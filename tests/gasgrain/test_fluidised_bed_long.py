"""Slow tier: a longer fluidised run of the demo's bed (the settled 6 mm bed of the
paper's box, Table 1's gas and particles), long enough for a time-mean plateau.

Reference: a fluidised bed's pressure drop carries its weight. At 1.6 m/s, 1.3 x the
Ergun/Eq. 34 lift-off velocity, the gas's drop per settled bed height, averaged over
the second half of a 0.6 s run (0.3 s of sampling), must be the bed's weight per
volume, (1 - eps_void) (rho_p - rho_g) g, within 5 %: the plateau fluctuates as
bubbles pass (the demo's 2 s run at 1.6 m/s: 0.65 % under the weight, +-450 Pa/m, 8 %
per sample), and 0.3 s holds only a few bubbles (measured here: -3.2 %, +-297 Pa/m).
The bed's momentum balance closes too: the gas carries the weight, what the walls
take and the bed's acceleration, within 0.01 of the weight (measured 0.0035: walls
+0.0029, inertia -0.0310). The bed is fluidised and below the lid: mean expansion
2-50 % (measured 23 %). About two minutes (measured 122 s), after the bed's settling
(2 minutes, shared with the fast tier's tests in a full run).
"""

import numpy as np
import pytest

from gasgrain.analysis import inertia_share
from gasgrain.correlations import liftoff_gradient
from gasgrain.cases import cases_of
from gasgrain.fluidised_bed import run_inflow
from gasgrain.scene import load
from tests.support.demos import SCENE


@pytest.mark.slow
def test_fluidised_plateau_carries_the_weight(settled_6mm_record):
    bed = settled_6mm_record
    scene = load(SCENE, ["cases.duration=0.6", "cases.sample_after=0.3",
                         "cases.resolved=[0.006]", "cases.coarse_grain=[]",
                         "output.snapshot=false"])
    (case,) = cases_of(scene)
    r = run_inflow(scene, case, bed, 1.6, None)
    line = liftoff_gradient(1 - bed["packing"]["bulk"], 1000.0, 1.2)
    gas, walls, inertia = r.mean / line, np.mean(r.wall_load), inertia_share(r)
    print(f"\n1.6 m/s: plateau {r.mean:.0f} +- {r.std:.0f} Pa/m against the weight {line:.0f} "
          f"({gas - 1:+.4f}); walls {walls:+.4f}, inertia {inertia:+.4f}, expansion "
          f"{np.mean(r.expansion):+.4f}, {r.wall_s:.0f} s wall")
    assert gas == pytest.approx(1.0, rel=0.05)
    assert gas == pytest.approx(1.0 + walls + inertia, abs=0.01)
    assert 0.02 < np.mean(r.expansion) < 0.5  # fluidised, below the lid
