"""The paper's fill of its box with 6 mm spheres (Table 1 parameters), settled.

Reference: Table 2 of the paper, d = 6 mm: bed packing fraction 0.619, bulk 0.587,
N = 10,374; tolerance +-0.02 on both fractions (the issue's; LIGGGHTS 3.8.0 gives 0.613
in the interior and 0.572-0.590 in bulk on this scene depending on the bed height
definition). N depends on the stopping rule of the fill: within 10 %.
Definitions: dem_core.packing. Runs demos/settle_bed.py's settle() (about 2 minutes).
"""

import pytest


def test_six_mm_bed_packing_matches_table2(settle_demo, settled_6mm_bed):
    sim, res = settled_6mm_bed
    eps, eps_b, n = settle_demo.TABLE2[0.006]
    print(f"\nN = {res['n']}, eps = {res['bed']:.4f}, eps_b = {res['bulk']:.4f}, "
          f"H = {res['height']:.4f} m, {res['wall_s']:.0f} s wall")
    assert res["bed"] == pytest.approx(eps, abs=0.02)
    assert res["bulk"] == pytest.approx(eps_b, abs=0.02)
    assert res["n"] == pytest.approx(n, rel=0.10)
    assert res["height"] == pytest.approx(2.0 / 3.0 * 0.306, rel=0.05)
