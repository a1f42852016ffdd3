"""Scenes of kind = "bed": any vessel, its boundary roles, particle species, a fill, a
schedule and probes, read into typed tables and run (docs/guide/bed_scenes.md)."""
