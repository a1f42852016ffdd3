"""Fixtures shared by the test folders."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def settle_demo():
    """demos/settle_bed.py as a module."""
    spec = importlib.util.spec_from_file_location("settle_bed", ROOT / "demos" / "settle_bed.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def settled_6mm_bed(settle_demo):
    """The paper's box filled with 6 mm spheres and settled (about a minute, once)."""
    return settle_demo.settle(0.006, verbose=False)
