"""gasgrain's DEM core: spheres, walls, materials and contact laws (linear
spring-dashpot, Hertz-Mindlin, rolling resistance).

The compiled module ``dem_core._core`` is private; scripts use the classes here.
"""

from dem_core.contact import ContactLaw, ContactModel, Material
from dem_core.contact_history import ContactHistory
from dem_core.simulation import InstabilityError, Simulation, TimeStepWarning
from dem_core.surfaces import TriangleSurface

__all__ = ["ContactHistory", "ContactLaw", "ContactModel", "InstabilityError", "Material",
           "Simulation", "TimeStepWarning", "TriangleSurface"]
