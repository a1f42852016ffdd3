"""gmsh generators for gasgrain vessels, each with named boundary tags."""

from meshes.box import box_bed

__all__ = ["box_bed"]
