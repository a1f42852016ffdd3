"""The repository's paths, and the demos (scripts, not a package) loaded as modules."""

import importlib.util
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[2]
DEMOS = ROOT / "demos"
#: the shipped scene of the paper's fluidised bed
SCENE = DEMOS / "scenes" / "fluidised_bed.toml"


def load_demo(name: str) -> ModuleType:
    """demos/<name>.py as a module (its functions and constants; main() is not run)."""
    spec = importlib.util.spec_from_file_location(name, DEMOS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
