"""Fixtures shared by the test folders; the helpers they wrap live in tests/support."""

import pytest

from dem_core.packing import measure_packing
from tests.support import processes
from tests.support.demos import load_demo


@pytest.fixture(scope="session")
def settle_demo():
    return load_demo("settle_bed")


@pytest.fixture(scope="session")
def falling_demo():
    return load_demo("falling_particle")


@pytest.fixture(scope="session")
def settled_6mm_bed(settle_demo):
    """The paper's box filled with 6 mm spheres and settled (about a minute, once)."""
    return settle_demo.settle(0.006, verbose=False)


@pytest.fixture(scope="session")
def settled_6mm_record(settled_6mm_bed):
    """That bed as gasgrain.fluidised_bed's runs take it: positions, radii, materials,
    contact history and packing."""
    sim, _ = settled_6mm_bed
    pk = measure_packing(sim.positions, sim.radii, (0, 0, 0), (0.102, 0.306, 0.102))
    return {"x": sim.positions.copy(), "r": sim.radii.copy(), "materials": sim.materials.copy(),
            "history": sim.contact_history(),
            "packing": {"n": pk.n, "bed": pk.bed, "bulk": pk.bulk, "height": pk.height}}


@pytest.fixture(scope="session")
def run_case():
    """run_case(script, ranks, *args): tests.support.processes.run_case."""
    return processes.run_case


@pytest.fixture(scope="session")
def kill_after():
    """kill_after(cmd, cwd, file, seconds): tests.support.processes.kill_after."""
    return processes.kill_after
