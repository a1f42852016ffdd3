"""gasgrain: scenes, studies and the command line on top of dem_core, fem_gas and
coupling."""
