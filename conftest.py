"""Test options for the whole repository: the slow tier.

`pytest tests` runs the fast tier (`make test`); `pytest tests --runslow` adds the
long validations marked @pytest.mark.slow (`make validate`); `pytest tests --runslow
-m slow` runs those alone.
"""

import pytest


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true",
                     help="also run the long validations (@pytest.mark.slow)")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a long validation, run by make validate (--runslow)")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="long validation: run with make validate (--runslow)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
