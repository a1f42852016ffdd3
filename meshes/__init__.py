"""gmsh generators for gasgrain vessels, each with named boundary tags."""

from meshes.box import box_bed
from meshes.cylinder import cylinder_bed
from meshes.hopper import silo
from meshes.spouted import spouted_bed

#: The generators by the name `gasgrain mesh KIND` uses.
VESSELS = {"box": box_bed, "cylinder": cylinder_bed, "spouted": spouted_bed, "silo": silo}

__all__ = ["VESSELS", "box_bed", "cylinder_bed", "silo", "spouted_bed"]
