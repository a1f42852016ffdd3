"""gasgrain's DEM core: spheres, walls and the linear spring-dashpot contact law.

The compiled module ``dem_core._core`` is private; scripts use the classes here.
"""

from dem_core.contact import ContactLaw
from dem_core.contact_history import ContactHistory
from dem_core.simulation import InstabilityError, Simulation, TimeStepWarning
from dem_core.surfaces import TriangleSurface

__all__ = ["ContactHistory", "ContactLaw", "InstabilityError", "Simulation", "TimeStepWarning", "TriangleSurface"]
