"""Exchange between particles and gas fields: particle location in the gas mesh,
deposition and interpolation operators, and the exchange of one coupling step.

The names below are imported on first use, so that `coupling.policy` (plain numbers)
can be read without importing the gas stack."""

from importlib import import_module

_WHERE = {"GasParticleExchange": "coupling.exchange", "ParticleLocator": "coupling.locate",
          "CoupledSimulation": "coupling.loop", "CouplingError": "coupling.loop",
          "CouplingWarning": "coupling.loop"}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module 'coupling' has no attribute {name!r}")
    return getattr(import_module(_WHERE[name]), name)
