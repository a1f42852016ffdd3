"""Exchange between particles and gas fields: particle location in the gas mesh,
deposition and interpolation operators, and the exchange of one coupling step."""

from coupling.exchange import GasParticleExchange
from coupling.locate import ParticleLocator
from coupling.loop import CoupledSimulation, CouplingError, CouplingWarning

__all__ = ["CoupledSimulation", "CouplingError", "CouplingWarning", "GasParticleExchange", "ParticleLocator"]
