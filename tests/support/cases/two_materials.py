"""The two-material Hertz-Mindlin model the parallel and vessel case scripts share:
glass and polymer spheres, steel walls, EPSD rolling resistance (soft grades: a DEM
step of ~10 us for 4-6 mm spheres)."""

from dem_core import ContactModel, Material

TWO_MATERIALS_HERTZ = ContactModel(
    [Material("glass", 2500.0, youngs_modulus=5e6, poisson_ratio=0.25, restitution=0.6,
              friction=0.3, rolling_friction=0.05),
     Material("polymer", 1000.0, youngs_modulus=2e6, poisson_ratio=0.35, restitution=0.8,
              friction=0.4, rolling_friction=0.1),
     Material("steel", 7800.0, youngs_modulus=2e7, restitution=0.7, friction=0.2,
              rolling_friction=0.02)],
    law="hertz_mindlin", rolling="epsd", wall_material="steel", impact_velocity=2.0)
