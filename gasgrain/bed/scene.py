"""Reading a `kind = "bed"` scene: TOML tables into gasgrain.bed.model's dataclasses,
then the checks that span tables (a boundary role per mesh group, a material per
species, sizes that make sense, probes on boundaries that exist). Everything here
runs on load, before any work; the checks that need the meshed vessel (a fill region
inside it, flat open boundaries) run when it is meshed (gasgrain.bed.geometry)."""

from __future__ import annotations

import copy
import inspect
import math
from collections import Counter
from pathlib import Path

from gasgrain.bed.model import (PARTICLE_PROBES, BedScene, Boundary, Contact, Fill, Gas, Output, Probe, Run,
                                SceneTable, Settle, Species, Vessel)
from gasgrain.tables import did_you_mean, read_table, read_tables
from gasgrain.scene_checks import (MAX_PARTICLES, check_finite, check_gas_solver,
                                   check_petsc_options)
from gasgrain.scene_schema import SceneError, shown

SECTIONS = ("scene", "vessel", "boundaries", "species", "fill", "settle", "contact",
            "materials", "gas", "run", "output", "probes", "quick")


def merged(base, over):
    """`over` laid on `base`: tables key by key, arrays of tables entry by entry."""
    if isinstance(base, dict) and isinstance(over, dict):
        return {**base, **{k: merged(base[k], v) if k in base else v for k, v in over.items()}}
    if (isinstance(base, list) and isinstance(over, list) and over
            and all(isinstance(t, dict) for t in base + over)):
        return [merged(base[k], t) if k < len(base) else t for k, t in enumerate(over)] + \
            base[len(over):]
    return over


def quick_applied(raw: dict, overridden: dict) -> dict:
    """raw with its [quick] table laid over it when `overridden` (raw with the command
    line's --set) has scene.quick = true; the command line then still has the last word."""
    head = read_table(SceneTable, "scene", overridden.get("scene", {}))
    quick = raw.get("quick", {})
    if not isinstance(quick, dict):
        raise SceneError("[quick] must be a table laid over the scene's, e.g. "
                         "[quick] run = {duration = 0.2}")
    return merged(raw, quick) if head.quick else raw


def read_bed_scene(raw: dict, base: Path) -> BedScene:
    check_finite(raw)
    for name in raw:
        if name not in SECTIONS:
            raise SceneError(f"unknown section [{name}]" + did_you_mean(name, SECTIONS))
    scene = BedScene(
        scene=read_table(SceneTable, "scene", raw.get("scene", {})),
        vessel=read_table(Vessel, "vessel", raw.get("vessel", {})),
        boundaries=read_tables(Boundary, "boundaries", raw.get("boundaries"), at_least=1),
        species=read_tables(Species, "species", raw.get("species"), at_least=1),
        fill=read_table(Fill, "fill", raw.get("fill", {})),
        settle=read_table(Settle, "settle", raw.get("settle", {})),
        contact=read_table(Contact, "contact", raw.get("contact", {})),
        materials=[],
        gas=read_table(Gas, "gas", raw["gas"]) if "gas" in raw else None,
        run=read_table(Run, "run", raw.get("run", {})),
        output=read_table(Output, "output", raw.get("output", {})),
        probes=read_tables(Probe, "probes", raw.get("probes")),
        base=base, source=copy.deepcopy(raw))
    _check_vessel(scene)
    _check_boundaries(scene)
    _read_materials(scene, raw)
    _check_fill(scene)
    counted = scene.fill.method != "file"
    _once("[[species]] name", [s.name for s in scene.species])
    for k, s in enumerate(scene.species):
        _check_species(f"species[{k}]", s, counted)
    if counted and not scene.fill.height:  # (with a height they are shares)
        _check_count(scene)
    _check_gas(scene)
    _check_probes(scene)
    return scene


def vessel_groups(scene: BedScene) -> list[str]:
    """The surface groups of the vessel's mesh (read from the file, without meshing)."""
    from meshes import VESSEL_GROUPS

    if scene.vessel.generator:
        return list(VESSEL_GROUPS[scene.vessel.generator])
    path = Path(scene.vessel.mesh)
    if path.suffix == ".geo":
        return _geo_groups(path)
    import meshio

    try:
        mesh = meshio.read(path)
    except (Exception, SystemExit) as e:  # meshio raises many kinds (and exits) on a bad file
        raise SceneError(f"vessel.mesh = {str(path)!r} cannot be read as a mesh "
                         f"({type(e).__name__}: {str(e)[:200]})") from None
    groups = sorted(name for name, (_, dim) in mesh.field_data.items() if dim == 2)
    if not groups:
        raise SceneError(f"vessel.mesh = {str(path)!r} has no named surface groups; name its "
                         f"boundary surfaces with gmsh physical groups (inlet, walls, ...)")
    from gasgrain.bed.geometry import SPLIT_CELLS

    if not any(c.type in SPLIT_CELLS for c in mesh.cells):
        raise SceneError(f"vessel.mesh = {str(path)!r} holds no tetrahedra or hexahedra; give "
                         f"a 3D mesh of the vessel's volume (gmsh: Mesh 3; gmsh writes only "
                         f"the elements of physical groups: put the volume in one)")
    return groups


def _check_vessel(scene: BedScene) -> None:
    from meshes import VESSELS

    v = scene.vessel
    if bool(v.mesh) == bool(v.generator):
        raise SceneError("[vessel] needs exactly one of mesh = 'FILE.msh' and generator = "
                         f"'{' / '.join(VESSELS)}' (got mesh = {v.mesh!r}, generator = "
                         f"{v.generator!r})")
    if v.mesh:
        path = Path(v.mesh) if Path(v.mesh).is_absolute() else scene.base / v.mesh
        if not path.is_file():
            raise SceneError(f"vessel.mesh = {str(path)!r}: no such file; give a gmsh .msh "
                             f"(e.g. from `gasgrain mesh cylinder -o vessel.msh`) or a .geo")
        v.mesh = str(path)
    elif v.parameters:
        known = [n for n in inspect.signature(VESSELS[v.generator]).parameters if n != "path"]
        for name, value in v.parameters.items():
            if name not in known:
                raise SceneError(f"unknown key vessel.parameters.{name} of generator "
                                 f"{v.generator!r}" + did_you_mean(name, known))
            numbers = value if isinstance(value, list) else [value]
            if not numbers or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                      and x > 0 for x in numbers):
                raise SceneError(f"vessel.parameters.{name} = {shown(value)}: must be a number "
                                 f"> 0 (m), or a list of them")
    if v.generator:
        _check_cell_count(v.generator, v.parameters)
    if math.hypot(*v.gravity) == 0.0:
        raise SceneError("vessel.gravity = [0, 0, 0]: the bed needs gravity to settle; give "
                         "e.g. [0, -9.81, 0]")


def _check_cell_count(generator: str, parameters: dict) -> None:
    from gasgrain.scene_checks import MAX_CELLS
    from meshes.estimate import estimated_cells

    try:
        n = estimated_cells(generator, parameters)
    except (TypeError, ValueError):  # (the generator names what is wrong when it runs)
        return
    if n > MAX_CELLS:
        raise SceneError(f"vessel.parameters = {shown(parameters)}: the {generator} would have "
                         f"~{n:.2g} cells, beyond the {MAX_CELLS:.0e} one run can hold; raise "
                         f"its mesh size (h, orifice_h, inlet_h; in m) or shrink the vessel")


def _geo_groups(path: Path) -> list[str]:
    """The surface groups of a gmsh .geo script (meshed when the run starts)."""
    from meshes.tagging import geo_groups, gmsh_session

    with gmsh_session():
        try:
            surfaces, volumes = geo_groups(path)
        except ValueError as e:
            raise SceneError(f"vessel.mesh = {str(path)!r}: {str(e)[:200]}") from None
    if not surfaces or not volumes:
        raise SceneError(f"vessel.mesh = {str(path)!r} defines no Physical "
                         f"{'Surface' if not surfaces else 'Volume'}: name the boundary "
                         f"surfaces (inlet, walls, ...) and the volume with physical groups "
                         f"(gmsh meshes and writes only those)")
    return surfaces


def _check_boundaries(scene: BedScene) -> None:
    groups = vessel_groups(scene)
    named = Counter(b.group for b in scene.boundaries)
    for group, n in named.items():
        if n > 1:
            raise SceneError(f"[[boundaries]] names group {group!r} {n} times: give each group "
                             f"one role")
        if group not in groups:
            raise SceneError(f"[[boundaries]] group {group!r} is not in the vessel's mesh"
                             + did_you_mean(group, groups))
    missing = [g for g in groups if g not in named]
    if missing:
        raise SceneError(f"the vessel's boundary group(s) {missing} have no [[boundaries]] "
                         f"table; give each group a role (particles = 'wall' / 'open', gas = "
                         f"'inlet' / 'outlet' / 'wall' / 'slip')")
    for k, b in enumerate(scene.boundaries):
        where = f"boundaries[{k}] ({b.group})"
        inlet_keys = {"velocity": (b.velocity, 0.0), "profile": (b.profile, "uniform"),
                      "direction": (b.direction, [])}
        for name, (value, unset) in inlet_keys.items():
            if b.gas != "inlet" and value != unset:
                raise SceneError(f"{where}: {name} = {shown(value)} applies to gas = 'inlet' "
                                 f"only (this group is gas = {b.gas!r})")
        if b.direction and not any(b.direction):
            raise SceneError(f"{where}: direction = {b.direction} has no length; give the "
                             f"flow's direction, or [] for the inward normal")
        if b.particles != "open" and b.open_at:
            raise SceneError(f"{where}: open_at = {b.open_at:g} applies to particles = 'open' "
                             f"only")
        if b.open_at >= scene.run.duration:
            raise SceneError(f"{where}: open_at = {b.open_at:g} s is not before the run's end "
                             f"(run.duration = {scene.run.duration:g} s)")


def _read_materials(scene: BedScene, raw: dict) -> None:
    """[[materials]] (or the one material of [contact]'s keys and the first species'
    density), each species' material and the wall's, checked by the scenes' material
    rules (gasgrain.materials)."""
    from gasgrain.materials import check_contact, check_named, read_materials
    from gasgrain.scene_model import MaterialTable

    if "materials" not in raw:
        for k, s in enumerate(scene.species):
            if not s.density:
                raise SceneError(f"species[{k}] ({s.name}) has no density: give density "
                                 f"(kg/m^3), or [[materials]] tables with theirs")
    c = scene.contact
    scene.materials = read_materials(raw, MaterialTable(
        name="default", density=scene.species[0].density, stiffness=c.stiffness,
        restitution=c.restitution, friction=c.friction))
    wall = scene.vessel.wall_material
    check_named(scene.materials, sorted({s.material for s in scene.species if s.material})
                + [wall] * bool(wall))
    check_contact(c, scene.materials, wall)
    first = scene.materials[0].name
    for s in scene.species:
        s.material = s.material or first


def _check_species(where: str, s: Species, counted: bool) -> None:
    names = f"{where} ({s.name})"
    if not counted:
        if s.count or s.mass:
            raise SceneError(f"{names}: fill.method = 'file' places the particles the file "
                             f"lists; leave out count and mass")
        return
    if (s.count > 0) == (s.mass > 0):
        raise SceneError(f"{names}: give exactly one of count and mass (got count = {s.count}, "
                         f"mass = {s.mass:g})")
    if s.distribution in ("single", "normal", "lognormal") and not s.diameter > 0:
        raise SceneError(f"{names}: distribution = {s.distribution!r} needs diameter > 0 (m)")
    if s.distribution == "normal" and not s.std > 0:
        raise SceneError(f"{names}: distribution = 'normal' needs std > 0 (m); for one size "
                         f"use distribution = 'single'")
    if s.distribution == "lognormal" and not s.sigma > 0:
        raise SceneError(f"{names}: distribution = 'lognormal' needs sigma > 0 (of ln d)")
    if s.distribution == "table" and not s.sizes:
        raise SceneError(f"{names}: distribution = 'table' needs sizes = [[d, mass_fraction], ...]")
    if s.distribution == "uniform" and not 0 < s.min_diameter < s.max_diameter:
        raise SceneError(f"{names}: distribution = 'uniform' needs 0 < min_diameter < "
                         f"max_diameter (got {s.min_diameter:g}, {s.max_diameter:g} m)")
    if s.distribution == "normal" and not s.min_diameter and s.diameter - 3 * s.std <= 0:
        raise SceneError(f"{names}: diameter - 3 std = {s.diameter - 3 * s.std:g} m is not a "
                         f"size; give min_diameter > 0 to truncate the distribution there")
    if s.min_diameter and s.max_diameter and not s.min_diameter < s.max_diameter:
        raise SceneError(f"{names}: min_diameter = {s.min_diameter:g} must be below "
                         f"max_diameter = {s.max_diameter:g} (m)")


def _once(what: str, names: list[str]) -> None:
    twice = [n for n, k in Counter(names).items() if k > 1]
    if twice:
        raise SceneError(f"{what} {twice[0]!r} is given twice: give each its own name")


def _check_count(scene: BedScene) -> None:
    from gasgrain.bed.sizes import mean_particle_mass

    from gasgrain.bed.fill import density_of

    total = sum(s.count or s.mass / mean_particle_mass(s, density_of(scene, k))
                for k, s in enumerate(scene.species))
    if total > MAX_PARTICLES:
        raise SceneError(f"[[species]]: ~{total:.2g} particles, beyond the {MAX_PARTICLES:.0e} "
                         f"one run can hold (sizes are in m, masses in kg)")


def _check_fill(scene: BedScene) -> None:
    f = scene.fill
    if bool(f.region_lo) != bool(f.region_hi):
        raise SceneError("fill.region_lo and fill.region_hi go together: give both, or "
                         "neither for the vessel's bounds")
    if f.region_lo and not all(a < b for a, b in zip(f.region_lo, f.region_hi)):
        raise SceneError(f"fill.region_lo = {f.region_lo} must lie below fill.region_hi = "
                         f"{f.region_hi} in x, y and z (m)")
    if f.method == "file":
        path = Path(f.file) if Path(f.file).is_absolute() else scene.base / f.file
        if not f.file or not path.is_file():
            raise SceneError(f"fill.file = {f.file!r}: no such file; method 'file' needs a CSV "
                             f"with columns x, y, z, diameter [, species], a .vtp or a "
                             f"settled bed's .npz")
        f.file = str(path)
    elif f.file:
        raise SceneError(f"fill.file = {f.file!r} is read by fill.method = 'file' only")
    if f.height and f.method != "rain":
        raise SceneError(f"fill.height = {f.height:g} m is reached by a rain fill only: set "
                         f"fill.method = 'rain', or leave fill.height out and give the "
                         f"species' count or mass")


def _check_gas(scene: BedScene) -> None:
    roles = {b.gas for b in scene.boundaries}
    if scene.gas is None:
        coarse = [s.name for s in scene.species if s.coarse_grain != 1.0]
        if coarse:
            raise SceneError(f"species {coarse[0]!r}: coarse_grain scales the gas drag; the "
                             f"scene has no [gas] (a DEM-only coarse grain is just larger "
                             f"particles: give their diameter)")
        inlets = [b.group for b in scene.boundaries if b.gas == "inlet"]
        if inlets:
            raise SceneError(f"boundary {inlets[0]!r} is a gas inlet, but the scene has no "
                             f"[gas] table; add [gas] (its keys have defaults) or make it a wall")
        return
    check_gas_solver(scene.gas)
    check_petsc_options(scene.gas)
    if not roles & {"inlet", "outlet"}:
        raise SceneError("[gas]: no boundary is a gas inlet or outlet; give at least one "
                         "(boundaries: gas = 'inlet' / 'outlet')")
    if scene.gas.start >= scene.run.duration:
        raise SceneError(f"gas.start = {scene.gas.start:g} s is not before the run's end "
                         f"(run.duration = {scene.run.duration:g} s)")


def _check_planes(where: str, p) -> None:
    """A gas probe on boundary groups or on planes across gravity, not both."""
    planes = {"pressure_drop": 2, "pressure_gradient": 2, "gas_flow": 1}.get(p.kind, 0)
    if p.bed_fractions and (planes != 2 or p.between or p.heights):
        raise SceneError(f"{where}: bed_fractions place a pressure_drop or pressure_gradient "
                         f"probe's planes; give them alone (not with between or heights)")
    if p.heights and not planes:
        raise SceneError(f"{where}: heights place a pressure_drop, pressure_gradient or "
                         f"gas_flow probe; kind = {p.kind!r} takes none")
    if p.kind == "pressure_gradient" and (p.between or not (p.heights or p.bed_fractions)):
        raise SceneError(f"{where}: kind = 'pressure_gradient' is fitted between two planes: "
                         f"give heights = [h1, h2] (m) or bed_fractions = [f1, f2]"
                         + (", not between" if p.between else ""))
    if p.heights and (p.between or p.boundary):
        raise SceneError(f"{where}: give heights (planes) or "
                         f"{'between' if planes == 2 else 'boundary'} (groups), not both")
    if p.heights and len(p.heights) != planes:
        raise SceneError(f"{where}: kind = {p.kind!r} takes {planes} height"
                         f"{'s' if planes > 1 else ''} (got {p.heights})")
    if planes == 2 and len(p.heights) == 2 and p.heights[0] == p.heights[1]:
        raise SceneError(f"{where}: heights = {p.heights} are one plane; give two heights")
    if p.kind == "pressure_drop" and not (p.between or p.heights or p.bed_fractions):
        raise SceneError(f"{where}: kind = 'pressure_drop' needs between = [group, group], "
                         f"heights = [h1, h2] (m) or bed_fractions = [f1, f2]")
    if p.kind == "gas_flow" and not (p.boundary or p.heights):
        raise SceneError(f"{where}: kind = 'gas_flow' needs boundary = GROUP or heights = [h] "
                         f"(m)")


def _check_probes(scene: BedScene) -> None:
    _once("[[probes]] name", [p.name for p in scene.probes])
    groups = {b.group: b for b in scene.boundaries}
    for k, p in enumerate(scene.probes):
        where = f"probes[{k}] ({p.name})"
        needs_gas = p.kind in ("pressure_drop", "pressure_gradient", "gas_flow")
        if needs_gas and scene.gas is None:
            raise SceneError(f"{where}: kind = {p.kind!r} measures the gas; the scene has no [gas]")
        _check_planes(where, p)
        on = p.between if p.kind == "pressure_drop" else [p.boundary] if p.kind in (
            "outflow", "gas_flow") and not p.heights else []
        for group in on:
            if group not in groups:
                raise SceneError(f"{where}: boundary {group!r} is not a [[boundaries]] group"
                                 + did_you_mean(group, groups))
        if p.kind == "outflow" and groups[p.boundary].particles != "open":
            raise SceneError(f"{where}: particles leave only through an open boundary; "
                             f"{p.boundary!r} is particles = 'wall'")
        if p.species and p.species not in {s.name for s in scene.species}:
            raise SceneError(f"{where}: species {p.species!r} is not a [[species]] name"
                             + did_you_mean(p.species, [s.name for s in scene.species]))
        if p.kind == "mixing_index" and not p.species:
            raise SceneError(f"{where}: kind = 'mixing_index' samples one species against the "
                             f"rest: give species = NAME")
        if bool(p.region_lo) != bool(p.region_hi) or (p.region_lo and not all(
                a < b for a, b in zip(p.region_lo, p.region_hi))):
            raise SceneError(f"{where}: region_lo and region_hi go together, region_lo below "
                             f"region_hi in x, y and z (got {p.region_lo}, {p.region_hi})")
        chosen = p.species or p.region_lo or p.radii or p.cell
        if chosen and p.kind not in PARTICLE_PROBES:
            raise SceneError(f"{where}: species, region and radii select particles; kind = "
                             f"{p.kind!r} measures {'the gas' if p.kind != 'outflow' else 'a boundary'}")
