"""The paper's fill of its box with 6 mm spheres (Table 1 parameters), settled.

Reference: Table 2 of the paper, d = 6 mm: bed packing fraction 0.619, bulk 0.587,
N = 10,374. A packing fraction is a statistic of one random fill: another code on
this scene (LIGGGHTS 3.8.0) gives 0.613 in the interior and 0.572-0.590 in bulk,
depending on the bed height definition, so the fractions are checked to +-0.02. N
depends on the stopping rule of the fill: within 10 %; the bed height is the fill's
target, 2/3 of the box, within 5 %. Measured: eps 0.627, eps_b 0.604 (the closest to
its bound), N = 11,172 (+7.7 %), H = 0.201 m (-1.4 %).
Definitions: dem_core.packing. Runs demos/settle_bed.py's settle() (about 2 minutes).
The slow tier settles the 4 mm bed of Table 2 as well.
"""

import pytest


def assert_table2_row(settle_demo, diameter: float, res: dict) -> None:
    """The settled bed `res` of `diameter` against its row of Table 2."""
    eps, eps_b, n = settle_demo.TABLE2[diameter]
    print(f"\nN = {res['n']}, eps = {res['bed']:.4f}, eps_b = {res['bulk']:.4f}, "
          f"H = {res['height']:.4f} m, {res['wall_s']:.0f} s wall")
    assert res["bed"] == pytest.approx(eps, abs=0.02)
    assert res["bulk"] == pytest.approx(eps_b, abs=0.02)
    assert res["n"] == pytest.approx(n, rel=0.10)
    assert res["height"] == pytest.approx(2.0 / 3.0 * 0.306, rel=0.05)


def test_six_mm_bed_packing_matches_table2(settle_demo, settled_6mm_bed):
    assert_table2_row(settle_demo, 0.006, settled_6mm_bed[1])


@pytest.mark.slow
def test_four_mm_bed_packing_matches_table2(settle_demo):
    """The 4 mm row of Table 2 (eps 0.623, eps_b 0.597, N = 35,640): 3.4 x the
    spheres of the 6 mm bed at a 0.54 x shorter step (t_c ~ d^1.5), about ten
    minutes (measured 571 s; N = 38,367 (+7.7 %), eps 0.624, eps_b 0.610, H 0.203 m);
    the same bounds and their reasons as the 6 mm bed."""
    assert_table2_row(settle_demo, 0.004, settle_demo.settle(0.004, verbose=False)[1])
