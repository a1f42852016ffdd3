"""The coupled vessel demos (demos/cylinder_bed.py, demos/spouted_bed.py) in their
short versions under mpiexec -n 2: each asserts its own physics (the fluidised
pressure drop against the bed weight; the spout, annulus and fountain of a spouted
bed at 1.3 x Mathur-Gishler's minimum spouting velocity) and that no particle is
lost; here we also check that the run was decomposed and particles migrated."""

from pathlib import Path

import pytest

DEMOS = Path(__file__).parents[2] / "demos"


@pytest.mark.parametrize("demo", ["cylinder_bed.py", "spouted_bed.py"])
def test_vessel_demo_on_two_ranks(run_case, demo):
    result = run_case(DEMOS / demo, 2, "--quick")
    assert result["ranks"] == 2
    assert result["migrated"] > 0  # particles crossed between the ranks' slabs
    assert result["n"] > 1000
