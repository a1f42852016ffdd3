"""Vessel generators (meshes/): named boundaries, and volumes and areas against their
analytic values.

References: the exact volumes and areas of the solids each generator builds (a
cylinder, a cone frustum under a cylinder, a cylinder with an orifice disk). Curved
boundaries are meshed by inscribed polygons, whose area falls short by
(2 pi / n)^2 / 6 with n = 2 pi R / h sides: 0.67 % for the vessels' circles at
h = R / 5 and 1.05 % for the small inlet/orifice disk meshed at a quarter of its
radius. Measured: volumes -0.2 to -0.5 %, flat faces -0.3 to -0.6 %, the small
disks -0.97 %; bounds 1 % and 2 % (the small disks).
"""

import math
import subprocess
import sys

import dolfinx_solver  # noqa: F401
import pytest
import ufl
from dolfinx import fem

from fem_gas.mesh_io import gmsh_session, read_msh
from meshes import VESSELS
from meshes.cylinder import BOUNDARY_NAMES as CYLINDER
from meshes.hopper import BOUNDARY_NAMES as SILO
from meshes.spouted import BOUNDARY_NAMES as SPOUTED


def measures(path):
    gm = read_msh(path)
    one = fem.Constant(gm.mesh, 1.0)
    ds = ufl.Measure("ds", domain=gm.mesh, subdomain_data=gm.facet_tags)
    volume = fem.assemble_scalar(fem.form(one * ufl.dx))
    return gm, volume, {n: fem.assemble_scalar(fem.form(one * ds(t)))
                        for n, t in gm.boundaries.items()}


def frustum(h, r1, r2):
    return math.pi * h / 3 * (r1 * r1 + r1 * r2 + r2 * r2)


CASES = {
    "cylinder": (dict(radius=0.05, height=0.3, h=0.01), CYLINDER,
                 math.pi * 0.05 ** 2 * 0.3,
                 {"inlet": (math.pi * 0.05 ** 2, 0.01), "outlet": (math.pi * 0.05 ** 2, 0.01),
                  "walls": (2 * math.pi * 0.05 * 0.3, 0.01)}),
    "spouted": (dict(radius=0.075, cone_height=0.1, height=0.35, inlet_radius=0.01, h=0.01),
                SPOUTED, frustum(0.1, 0.01, 0.075) + math.pi * 0.075 ** 2 * 0.25,
                {"inlet": (math.pi * 0.01 ** 2, 0.02), "outlet": (math.pi * 0.075 ** 2, 0.01)}),
    "silo": (dict(radius=0.05, height=0.2, orifice_radius=0.01, h=0.008), SILO,
             math.pi * 0.05 ** 2 * 0.2,
             {"orifice": (math.pi * 0.01 ** 2, 0.02), "top": (math.pi * 0.05 ** 2, 0.01),
              "floor": (math.pi * (0.05 ** 2 - 0.01 ** 2), 0.01)}),
}


@pytest.mark.parametrize("kind", sorted(CASES))
def test_vessel_boundaries_and_measures(tmp_path, kind):
    kwargs, names, volume, areas = CASES[kind]
    path = tmp_path / f"{kind}.msh"
    with gmsh_session():
        VESSELS[kind](path=path, **kwargs)
    gm, v, a = measures(path)
    assert sorted(gm.boundaries) == sorted(names)
    assert v == pytest.approx(volume, rel=0.01)
    for name, (exact, tol) in areas.items():
        assert a[name] == pytest.approx(exact, rel=tol), name


def test_mesh_command_line(tmp_path):
    out = tmp_path / "bed.msh"
    run = subprocess.run([sys.executable, "-m", "gasgrain.cli", "mesh", "cylinder", "--radius",
                          "0.04", "--height", "0.2", "--h", "0.01", "-o", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    _, v, _ = measures(out)
    assert v == pytest.approx(math.pi * 0.04 ** 2 * 0.2, rel=0.01)
    bad = subprocess.run([sys.executable, "-m", "gasgrain.cli", "mesh", "spouted",
                          "--inlet_radius", "0.2", "-o", str(tmp_path / "x.msh")],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "inlet_radius (0.2 m) must be below radius" in bad.stderr
    assert "Traceback" not in bad.stderr
