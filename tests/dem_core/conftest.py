import numpy as np
import pytest

from dem_core import ContactLaw, Simulation

RADIUS, DENSITY = 0.003, 1000.0
MASS = DENSITY * 4.0 / 3.0 * np.pi * RADIUS ** 3


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", help="run the long validations")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="long validation: run with make validate (--runslow)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


def make_sim(restitution=0.5, friction=0.0, gravity=(0.0, 0.0, 0.0), dt=None,
             overlap_limit=0.25, rotation=True, **kw):
    return Simulation(ContactLaw(stiffness=1.0e4, restitution=restitution, friction=friction, **kw),
                      gravity=gravity, dt=dt, overlap_limit=overlap_limit, rotation=rotation)
