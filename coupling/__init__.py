"""Exchange between particles and gas fields: particle location in the gas mesh (and,
next, deposition and interpolation operators and the coupled loop)."""

from coupling.locate import ParticleLocator
from coupling.exchange import GasParticleExchange

__all__ = ["GasParticleExchange", "ParticleLocator"]
