"""gmsh generators for gasgrain vessels, each with named boundary tags."""

from meshes import box, cylinder, hopper, spouted
from meshes.box import box_bed
from meshes.cylinder import cylinder_bed
from meshes.hopper import silo
from meshes.spouted import spouted_bed

#: The generators by the name `gasgrain mesh KIND` uses.
VESSELS = {"box": box_bed, "cylinder": cylinder_bed, "spouted": spouted_bed, "silo": silo}
#: The boundary groups each generator's mesh has.
VESSEL_GROUPS = {"box": box.BOUNDARY_NAMES, "cylinder": cylinder.BOUNDARY_NAMES,
                 "spouted": spouted.BOUNDARY_NAMES, "silo": hopper.BOUNDARY_NAMES}

__all__ = ["VESSELS", "VESSEL_GROUPS", "box_bed", "cylinder_bed", "silo", "spouted_bed"]
