"""Bad input gets a clear error before any work starts, naming the field, the value
and the fix (the scene-file cases are in test_scene.py; these are the ones that need
the mesh, the packing or the particles)."""

from pathlib import Path

import pytest

from dem_core import ContactLaw, Simulation
from gasgrain.scene import SceneError, load
from tests.support.demos import SCENE


def box_msh(path: Path, size=(0.102, 0.306, 0.102), cells=(10, 30, 10), names=None) -> Path:
    import gmsh

    from fem_gas.mesh_io import gmsh_session
    from meshes.box import box_bed
    with gmsh_session():
        box_bed(size, cells, hexahedra=False)
        if names is not None:  # rename the groups
            for dim, tag in gmsh.model.getPhysicalGroups(2):
                old = gmsh.model.getPhysicalName(dim, tag)
                gmsh.model.removePhysicalName(old)
                gmsh.model.setPhysicalName(dim, tag, names.get(old, old))
        gmsh.write(str(path))
    return path


def test_a_good_mesh_file_is_accepted(tmp_path):
    scene = load(SCENE, [f"vessel.mesh='{box_msh(tmp_path / 'bed.msh')}'"])
    assert scene.vessel.mesh.endswith("bed.msh")


@pytest.mark.parametrize("case, words", [
    ("missing", ["vessel.mesh", "no such file"]),
    ("garbage", ["vessel.mesh", "cannot be read as a gmsh mesh"]),
    ("no outlet", ["vessel.mesh", "no boundary group ['outlet']", "'top'"]),
    ("wrong box", ["vessel.mesh", "not the box", "vessel.size"]),
    ("too fine", ["vessel.mesh", "smallest gas cell", "below the contact cut-off 6.6 mm"]),
])
def test_bad_mesh_files(tmp_path, case, words):
    path = tmp_path / "bed.msh"
    if case == "garbage":
        path.write_text("$MeshFormat\nnot a mesh\n")
    elif case == "no outlet":
        box_msh(path, names={"outlet": "top"})
    elif case == "wrong box":
        box_msh(path, size=(0.1, 0.3, 0.1))
    elif case == "too fine":
        box_msh(path, cells=(20, 60, 20))
    with pytest.raises(SceneError) as err:
        load(SCENE, [f"vessel.mesh='{path}'"])
    for w in words:
        assert w in str(err.value)


def test_mesh_path_is_relative_to_the_scene(tmp_path):
    box_msh(tmp_path / "bed.msh")
    (tmp_path / "scene.toml").write_text("[vessel]\nmesh = 'bed.msh'\n")
    assert load(tmp_path / "scene.toml").vessel.mesh == str(tmp_path / "bed.msh")


def box_sim():
    sim = Simulation(ContactLaw())
    sim.add_box((0, 0, 0), (0.05, 0.05, 0.05))
    return sim


def test_particles_outside_the_domain():
    sim = box_sim()
    sim.add_particles([[0.01, 0.01, 0.01], [0.02, 0.06, 0.02]], 0.002, 1000.0)
    with pytest.raises(ValueError, match=r"1 particles lie outside the domain, behind plane "
                                         r"wall 3 .* id 1 at \[0.02, 0.06, 0.02\]"):
        sim.step()


def test_initial_overlaps_beyond_the_limit():
    sim = box_sim()
    sim.add_particles([[0.01, 0.01, 0.01], [0.0128, 0.01, 0.01]], 0.002, 1000.0)
    with pytest.raises(ValueError, match=r"overlaps .* by 30 % .* not a valid start"):
        sim.step()
    ok = box_sim()  # a touching pair is fine
    ok.add_particles([[0.01, 0.01, 0.01], [0.01399, 0.01, 0.01]], 0.002, 1000.0)
    ok.step()


def test_particles_outside_the_gas_mesh():
    import dolfinx_solver  # noqa: F401

    from coupling import CoupledSimulation
    from fem_gas import GasProperties, GasSolver, Inlet, box_mesh
    sim = Simulation(ContactLaw())
    sim.add_box((0, 0, 0), (0.1, 0.1, 0.1))
    sim.add_particles([[0.05, 0.05, 0.05], [0.05, 0.09, 0.05]], 0.002, 1000.0)
    gas = GasSolver(box_mesh(size=(0.1, 0.08, 0.1), cells=(2, 2, 2)), GasProperties(),
                    {"inlet": Inlet((0, 0.1, 0)), "outlet": "outlet", "walls": "wall"})
    with pytest.raises(ValueError, match=r"1 particles lie outside the gas mesh, e.g. id 1 "
                                         r"at \[0.05, 0.09, 0.05\]"):
        CoupledSimulation(sim, gas)


def test_gas_cells_below_the_contact_cutoff():
    import dolfinx_solver  # noqa: F401

    from coupling import CoupledSimulation
    from fem_gas import GasProperties, GasSolver, Inlet, box_mesh
    sim = Simulation(ContactLaw())
    sim.add_box((0, 0, 0), (0.04, 0.04, 0.04))
    sim.add_particles([[0.02, 0.02, 0.02]], 0.004, 1000.0)
    gas = GasSolver(box_mesh(size=(0.04, 0.04, 0.04), cells=(5, 5, 5)), GasProperties(),
                    {"inlet": Inlet((0, 0.1, 0)), "outlet": "outlet", "walls": "wall"})
    with pytest.raises(ValueError, match=r"smallest gas cell edge, 8 mm, is below the contact "
                                         r"cut-off 8.8 mm \(largest diameter 8 mm \+ skin\)"):
        CoupledSimulation(sim, gas)
