"""Checks of a whole scene that no single key's range can make: every number finite,
values the shape the schema expects, a bed that fits its vessel and a run that fits a
machine, PETSc options that PETSc accepts. All run on load, before any work, so a
scene that cannot run is refused in about a second with one line that names the key.
"""

from __future__ import annotations

import math
from collections import Counter

from gasgrain.scene_schema import SceneError, shown

#: Solids fraction assumed for a bed not settled yet (random packing of spheres).
ASSUMED_SOLIDS = 0.60
#: The most particles one run may hold: ~75 GB of DEM state at ~750 B per particle,
#: beyond any one machine; a bed estimated above it is a unit slip (mm for m) or a
#: vessel meant for a coarse grain.
MAX_PARTICLES = 100_000_000
#: The most gas cells of the box grid (4 unknowns per node: ~4e7 unknowns, tens of GB).
MAX_CELLS = 10_000_000
#: The most runs (cases x inflows) of one study: its pool, summary and tables hold them all.
MAX_RUNS = 1000
#: Particles across the box's floor (x and z) and layers in the fill, at least.
MIN_ACROSS = 2


def check_finite(raw: dict) -> None:
    """Every number anywhere in the scene is finite: inf and nan pass a range check
    such as 'v > 0' and then run forever or fail deep in a run."""
    stack = [(name, value) for name, value in raw.items()]
    while stack:
        where, value = stack.pop()
        if isinstance(value, float) and not math.isfinite(value):
            raise SceneError(f"{where} = {value}: not a finite number; give a number such "
                             f"as 0.5 or 1e-3")
        if isinstance(value, dict):
            stack += [(f"{where}.{k}", v) for k, v in value.items()]
        elif isinstance(value, list):
            stack += [(f"{where}[{k}]", v) for k, v in enumerate(value)]


def check_runs_distinct(scene) -> None:
    """Every run has its own name, and so its own folder and checkpoints: two inflows
    or two cases that print alike would overwrite each other's results."""
    from gasgrain.cases import cases_of

    inflows = Counter(f"{u:g}" for u in scene.cases.inflow)
    twice = sorted(u for u, k in inflows.items() if k > 1)
    if twice:
        raise SceneError(f"cases.inflow lists {', '.join(twice)} m/s more than once (to 6 "
                         f"significant digits): give each inflow once")
    cases = Counter(case.name for case in cases_of(scene))
    twice = sorted(n for n, k in cases.items() if k > 1)
    if twice:
        raise SceneError(f"cases.resolved / cases.coarse_grain give the run {twice[0]} more "
                         f"than once (a pair [d, d] is the resolved run of d): give each "
                         f"case once")
    runs = len(cases) * len(inflows)
    if runs > MAX_RUNS:
        raise SceneError(f"cases: {len(cases)} case(s) x {len(inflows)} inflow(s) = {runs} runs, "
                         f"beyond the {MAX_RUNS} of one study; split the sweep into several "
                         f"scenes")


def estimated_particles(scene, diameter: float) -> int:
    """Particles of one diameter rained into the box to its fill height, at the
    assumed random packing."""
    sx, sy, sz = scene.vessel.size
    volume = sx * sz * scene.vessel.fill_fraction * sy
    return int(round(ASSUMED_SOLIDS * volume / (math.pi / 6 * diameter ** 3)))


def check_scale(scene) -> None:
    """Each case's particles fit the box and the run fits a machine."""
    from gasgrain.scene import largest_diameter

    sx, sy, sz = scene.vessel.size
    fill = scene.vessel.fill_fraction * sy
    d_max = largest_diameter(scene)
    if MIN_ACROSS * d_max > min(sx, sz, fill):
        raise SceneError(f"the largest particle, {d_max * 1e3:.3g} mm, does not fit "
                         f"{MIN_ACROSS} across the box's floor (vessel.size x, z = {sx:g}, "
                         f"{sz:g} m) and {MIN_ACROSS} layers in its fill ({fill:g} m): use "
                         f"smaller particles or a larger vessel (sizes are in m)")
    c = scene.cases
    # a coarse-grain run holds its coarse particles; the resolved runs their own
    simulated = min(list(c.resolved) + [pair[1] for pair in c.coarse_grain])
    n = estimated_particles(scene, simulated)
    if n > MAX_PARTICLES:
        key = "cases.resolved" if simulated in c.resolved else "cases.coarse_grain"
        raise SceneError(f"{key}: a {simulated * 1e3:.3g} mm bed in vessel.size = "
                         f"{scene.vessel.size} m holds ~{n:.2g} particles, beyond the "
                         f"{MAX_PARTICLES:.0e} one run can hold (sizes are in m): use larger "
                         f"particles, a coarse grain or a smaller vessel")
    if not scene.vessel.mesh:
        cells = math.prod(scene.vessel.cells)
        if cells > MAX_CELLS:
            raise SceneError(f"vessel.cells = {scene.vessel.cells}: {cells:.2g} gas cells, "
                             f"beyond the {MAX_CELLS:.0e} one run can hold; use fewer cells")


def check_cell_size(smallest_edge: float, d_max: float, filter_length: float | None,
                    where: str) -> None:
    """Gas cells down to `smallest_edge` that can carry particles up to d_max with the
    exchange's smoothing (coupling.policy.cell_size_problem), else a SceneError
    naming `where`."""
    from coupling.policy import cell_size_problem
    from dem_core.simulation import SKIN_FRACTION_DEFAULT  # skin / largest diameter

    problem = cell_size_problem(smallest_edge, d_max, SKIN_FRACTION_DEFAULT * d_max,
                                filter_length)
    if problem:
        raise SceneError(f"{where}: {problem}")


def check_gas_solver(gas) -> None:
    """gas.solver and gas.discretisation (of a gasgrain.scene_model.GasModel) go together;
    the smoothing is given one way."""
    if gas.filter_length and gas.filter_diameters:
        raise SceneError(f"gas.filter_length = {gas.filter_length} and gas.filter_diameters = "
                         f"{gas.filter_diameters} both set the smoothing length: give one")
    if gas.solver == "ilu" and gas.discretisation != "equal-order":
        raise SceneError(f"gas.solver = 'ilu' needs gas.discretisation = 'equal-order' "
                         f"(got {gas.discretisation!r}: its pressure block has no "
                         f"diagonal for ILU); use 'lagged_lu' or 'auto'")


def check_petsc_options(gas) -> None:
    """gas.petsc_options (of a GasModel): flat, of plain values, and accepted by PETSc on
    a small system laid out as the gas solver's (imports PETSc only when options are
    given)."""
    options = gas.petsc_options
    if not options:
        return
    for name, value in options.items():
        if isinstance(value, (dict, list)) or not isinstance(value, (str, int, float, bool)):
            raise SceneError(f"gas.petsc_options.{name} = {shown(value)}: expected one number, "
                             f"string or boolean (PETSc options are flat: "
                             f"{{ksp_rtol = 1e-8, pc_type = 'ilu'}})")
        if name.startswith("-"):
            raise SceneError(f"gas.petsc_options.{name}: write the option without its leading "
                             f"'-', e.g. {name.lstrip('-')} = {shown(value)}")
    from fem_gas.petsc_check import rejected_option

    problem = rejected_option(options, gas.solver, gas.discretisation)
    if problem:
        raise SceneError(f"gas.petsc_options: {problem}")
