"""Helpers shared by the test folders: imported as ``tests.support.<module>``.

dem        the small DEM scenes' constants, make_sim and a triangulated floor
beds       the small coupled bed (DEM + gas) of the coupling tests
demos      the repository's paths and demos/<name>.py loaded as modules
processes  running case scripts (serially or under mpiexec) and killing runs
cases/     the scripts that processes.run_case runs in their own interpreter
"""
