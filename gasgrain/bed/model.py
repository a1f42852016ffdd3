"""The tables of a `kind = "bed"` scene: any vessel, its boundary roles, particle
species with size distributions, a fill, the settling, optional gas, the run, its
outputs and probes. Each is a dataclass whose fields carry their scene keys
(gasgrain.tables); the contact law, the gas model and the materials are the tables
both kinds of scene share (gasgrain.scene_model). gasgrain.bed.scene reads a TOML file
into them."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gasgrain.scene_model import Contact, GasModel, MaterialTable
from gasgrain.scene_schema import non_negative, positive, positive_list
from gasgrain.tables import REQUIRED, key


def three_numbers(v):
    return None if len(v) == 3 else "must be three numbers (x, y, z)"


def three_or_none(v):
    return None if len(v) in (0, 3) else "must be three numbers (x, y, z), or [] for none"


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def schedule(v):
    """A number, or [[t, value], ...] with t rising from 0 (piecewise linear)."""
    if _is_number(v):
        return None if v >= 0 else "must be >= 0"
    pairs_ok = isinstance(v, list) and v and all(
        isinstance(p, list) and len(p) == 2 and all(_is_number(x) for x in p) and p[1] >= 0
        for p in v)
    if not pairs_ok:
        return "must be a number >= 0 or a list of [t, value] pairs, e.g. [[0, 0], [0.1, 0.8]]"
    times = [p[0] for p in v]
    if times[0] < 0 or any(b <= a for a, b in zip(times, times[1:])):
        return "needs times >= 0 in rising order"
    return None


def size_table(v):
    for p in v:
        if not (isinstance(p, list) and len(p) == 2 and all(_is_number(x) for x in p)
                and p[0] > 0 and p[1] > 0):
            return "must be a list of [diameter, mass_fraction] pairs, both > 0"
    return None


def plane_heights(v):
    return None if len(v) <= 2 and all(_is_number(x) for x in v) else \
        "must be one height (gas_flow) or two (pressure_drop, pressure_gradient), in m"


def group_pair(v):
    return None if not v or (len(v) == 2 and all(isinstance(x, str) and x for x in v)) else \
        "must be two boundary group names, e.g. ['inlet', 'outlet']"


@dataclass
class SceneTable:
    kind: str = key(str, "bed", "", "what the scene runs: 'bed' (this page) or "
                    "'fluidised_bed' (the paper's study)", choices=("bed", "fluidised_bed"))
    name: str = key(str, "", "", "the run's name (default: the scene file's name)")
    quick: bool = key(bool, False, "", "apply the [quick] table's values over the scene's (a "
                      "short version for tests: `--set quick=true`)")


@dataclass
class Vessel:
    mesh: str = key(str, "", "", "a gmsh .msh of the vessel (relative to the scene file), its "
                    "boundary as named physical groups, or a .geo script gmsh meshes at the "
                    "run's start; or '' with a generator")
    generator: str = key(str, "", "", "a built-in vessel mesh (`gasgrain mesh KIND --help` "
                         "lists its parameters)", choices=("", "box", "cylinder", "spouted", "silo"))
    parameters: dict = key(dict, {}, "m", "the generator's parameters, e.g. {radius = 0.03, "
                           "height = 0.15, h = 0.012}")
    gravity: list = key(list, [0.0, -9.81, 0.0], "m/s^2", "gravity", three_numbers)
    wall_material: str = key(str, "", "", "material of the walls (a [[materials]] name; '': "
                             "the first)")


@dataclass
class Boundary:
    group: str = key(str, REQUIRED, "", "a physical group (surface) of the vessel's mesh")
    particles: str = key(str, "wall", "", "for the particles: 'wall', or 'open' (those that "
                         "cross it leave and are counted: an orifice, an outlet)",
                         choices=("wall", "open"))
    gas: str = key(str, "wall", "", "for the gas: 'inlet' (superficial velocity along the "
                   "inward normal), 'outlet' (zero traction), 'wall' (no slip) or 'slip'",
                   choices=("inlet", "outlet", "wall", "slip"))
    velocity: Any = key((int, float, list), 0.0, "m/s", "an inlet's superficial velocity: a "
                        "number, or [[t, U], ...] piecewise linear in the run's time (a ramp, "
                        "steps)", schedule, numbers=False)
    profile: str = key(str, "uniform", "", "an inlet's velocity across it: 'uniform', or "
                       "'parabolic' (1 - (r/R)^2 about its centroid, R its farthest vertex: "
                       "a pipe's developed flow, a jet), scaled so that its mean over the "
                       "group is `velocity`", choices=("uniform", "parabolic"))
    direction: list = key(list, [], "", "an inlet's flow direction ([]: the inward normal); "
                          "the gas enters at velocity x direction / |direction|, its flow "
                          "that times the cosine to the normal", three_or_none)
    open_at: float = key(float, 0.0, "s", "an open boundary is a wall until this time of the "
                         "run (an orifice opened after the settling)", non_negative)


@dataclass
class Species:
    name: str = key(str, REQUIRED, "", "the species' name (in outputs)")
    material: str = key(str, "", "", "its [[materials]] name ('': the first material)")
    density: float = key(float, 0.0, "kg/m^3", "particle density (0: the material's)",
                         non_negative)
    distribution: str = key(str, "single", "", "sizes: 'single' (all `diameter`), 'uniform' "
                            "(min_diameter..max_diameter), 'normal' (mean `diameter`, `std`), "
                            "'lognormal' (median `diameter`, `sigma` of ln d) or 'table' "
                            "(`sizes`)", choices=("single", "uniform", "normal", "lognormal",
                                                  "table"))
    diameter: float = key(float, 0.0, "m", "the size (single), mean (normal) or median "
                          "(lognormal)", non_negative)
    std: float = key(float, 0.0, "m", "normal: standard deviation", non_negative)
    sigma: float = key(float, 0.0, "", "lognormal: standard deviation of ln d", non_negative)
    min_diameter: float = key(float, 0.0, "m", "smallest size drawn (normal, lognormal: default "
                              "3 deviations below; uniform: required)", non_negative)
    max_diameter: float = key(float, 0.0, "m", "largest size drawn (normal, lognormal: default "
                              "3 deviations above; uniform: required)", non_negative)
    sizes: list = key(list, [], "m", "table: [[diameter, mass_fraction], ...]", size_table,
                      numbers=False)
    coarse_grain: float = key(float, 1.0, "", "coarse-grain factor s: each particle stands "
                              "for s^3 particles of d / s, whose drag it takes times s^3 "
                              "(Eq. 25, 28 of Hilton & Cleary); 1: resolved",
                              lambda v: None if v >= 1 else "must be >= 1")
    count: int = key(int, 0, "", "how many particles (or give mass)", non_negative)
    mass: float = key(float, 0.0, "kg", "their total mass (or give count)", non_negative)


@dataclass
class Fill:
    method: str = key(str, "lattice", "", "'lattice': a jittered lattice in the region, "
                      "lowest sites first, species mixed at random, released together; "
                      "'rain': layers of the region's top lattice layer released one after "
                      "another (the paper's fill); 'random': random places in the region, "
                      "no two closer than the largest diameter (random sequential "
                      "addition); 'file': positions and diameters from a CSV or a .vtp",
                      choices=("lattice", "rain", "random", "file"))
    region_lo: list = key(list, [], "m", "lower corner of the fill region, cut by the vessel "
                          "([]: the vessel's bounds)", three_or_none)
    region_hi: list = key(list, [], "m", "upper corner of the fill region ([]: the vessel's "
                          "bounds)", three_or_none)
    pitch: float = key(float, 1.1, "", "lattice pitch in largest diameters",
                       lambda v: None if v >= 1.0 else "must be >= 1 (spheres may not overlap)")
    jitter: float = key(float, 0.04, "", "random shift of each site, in largest diameters",
                        lambda v: None if 0 <= v < 0.05 else "must lie in [0, 0.05)")
    rain_speed: float = key(float, 1.0, "m/s", "rain: downward speed at release", positive)
    height: float = key(float, 0.0, "m", "rain: the settled bed's top to fill to, along "
                        "-gravity (the bed_height probe's measure); layers are released until "
                        "the bed will reach it, and the species' count or mass give their "
                        "shares of the mixture; 0: every particle given is rained in",
                        non_negative)
    file: str = key(str, "", "", "method 'file': a CSV with columns x, y, z, diameter and "
                    "optionally species (a name), or a .vtp with point arrays diameter (or "
                    "radius) and optionally species (an index from 0), as a run writes its "
                    "particles_*.vtp, or a settled bed's .npz as the fluidised-bed study "
                    "keeps it (with its contact springs); relative to the scene file")
    seed: int = key(int, 0, "", "random seed of sizes, sites and species", non_negative)


@dataclass
class Settle:
    max_time: float = key(float, 1.0, "s", "longest settling before the run", non_negative)
    rest_speed: float = key(float, 0.02, "m/s", "settled when the particles' rms speed falls "
                            "below this (checked from 10 rest_speed / g on: a bed let go at rest "
                            "has then started to fall)", positive)
    check_every: float = key(float, 0.01, "s", "interval between rest checks", positive)


@dataclass
class Gas(GasModel):
    start: float = key(float, 0.0, "s", "time of the run at which the gas is switched on",
                       non_negative)


@dataclass
class Run:
    duration: float = key(float, REQUIRED, "s", "simulated time after the settling", positive)
    rebalance_above: float = key(float, 0.0, "", "under mpiexec: cut the vessel afresh at the "
                                 "particles' positions when the fullest rank holds more than "
                                 "this times the mean per rank (checked at every sample; e.g. "
                                 "1.2); 0: never",
                                 lambda v: None if v == 0 or v > 1 else "must be 0 or > 1")


@dataclass
class Output:
    sample_every: float = key(float, 0.01, "s", "interval of the probes' time series "
                              "(probes.csv, flushed per row)", positive)
    sample_start: float = key(float, 0.0, "s", "the first sample after the settled bed's "
                              "(at t = 0), the others every sample_every after it (e.g. the "
                              "end of a start-up transient); 0: at sample_every",
                              non_negative)
    particles_every: float = key(float, 0.0, "s", "interval of ParaView particle files "
                                 "(particles_*.vtp, particles.pvd); 0: the start and end only",
                                 non_negative)
    gas_every: float = key(float, 0.0, "s", "interval of the gas's ParaView files (gas/u.bp, "
                           "gas/p_eps.bp: u, p, eps; VTX) once the gas is on; 0: the end only",
                           non_negative)
    paraview: bool = key(bool, True, "", "the particles' and the gas's ParaView files "
                         "(particles_*.vtp, particles.pvd, gas/) and the figures "
                         "(sections.png, probes.png); false: probes.csv and summary.json "
                         "only (e.g. the many runs of a sweep)")
    checkpoint_every: float = key(float, 0.1, "s", "interval of the run's checkpoints "
                                  "(run.ckpt.npz, removed when the run ends): a run stopped "
                                  "goes on from the last by `gasgrain run --resume DIR`; 0: "
                                  "none", non_negative)


@dataclass
class Study:
    analysis: str = key(str, REQUIRED, "", "the named study: 'fluidisation' (the scene run at "
                        "each of `velocities`, then Ergun's packed branch, the plateau against "
                        "the buoyant weight and the lift-off velocity; the vessel a column "
                        "above its inlet)", choices=("fluidisation",))
    velocities: list = key(list, REQUIRED, "m/s", "the inlet's superficial velocities, one run "
                           "each", positive_list)
    inlet: str = key(str, "", "", "the gas inlet whose velocity is set ('': the only one)")
    outlet: str = key(str, "", "", "the gas outlet the pressure drop is taken to ('': the "
                      "only one)")
    sample_after: float = key(float, 0.0, "s", "time of the run from which the probes are "
                              "averaged (0: the run's second half)", non_negative)


#: Probe kinds that read the particles in the probe's region (and species).
PARTICLE_PROBES = ("particles", "mass", "bed_height", "mean_height", "rise_velocity",
                   "kinetic_energy", "mixing_index")


@dataclass
class Probe:
    name: str = key(str, REQUIRED, "", "the probe's column in probes.csv")
    kind: str = key(str, REQUIRED, "", "'pressure_drop' (area-mean p of between[0] minus "
                    "between[1], or of the planes at heights or bed_fractions, Pa), "
                    "'pressure_gradient' (-dp/dh fitted by least squares over the pressure "
                    "nodes between the planes at heights or bed_fractions, Pa/m; the gas's "
                    "own weight included), "
                    "'gas_flow' (superficial gas volume flow out through `boundary`, or up "
                    "through the plane at heights[0]: the flux the solve conserves through "
                    "the layer of cells it cuts, m^3/s), 'outflow' (mass of particles that "
                    "left through `boundary`, kg, cumulative), 'wall_load' (the particles' "
                    "force on all walls along -gravity, N, the mean over the gas steps of the "
                    "sample_every before the sample: a floor carrying the bed reads minus "
                    "its weight, a lid holding it down plus); of the particles in the "
                    "region: 'particles' (count), 'mass' (kg), 'bed_height' (98th "
                    "percentile of their tops along -gravity, m), 'mean_height' (m), "
                    "'rise_velocity' (their centre of mass's velocity along -gravity, "
                    "m/s), 'kinetic_energy' (translational and rotational, J) or "
                    "'mixing_index' "
                    "(Lacey's, of `species` against the rest: 0 segregated, 1 random)",
                    choices=("pressure_drop", "pressure_gradient", "gas_flow", "outflow",
                             "wall_load")
                    + PARTICLE_PROBES)
    between: list = key(list, [], "", "pressure_drop: two boundary groups", group_pair,
                        numbers=False)
    boundary: str = key(str, "", "", "outflow, gas_flow: a boundary group")
    heights: list = key(list, [], "m", "pressure_drop, pressure_gradient (two), gas_flow "
                        "(one): planes across gravity at these heights along -gravity (the "
                        "bed_height probe's measure), instead of boundary groups",
                        plane_heights)
    bed_fractions: list = key(list, [], "", "pressure_drop, pressure_gradient: two planes "
                              "across gravity at these fractions of the settled bed's height "
                              "above the vessel's bottom (e.g. [0.15, 0.85]: within the bed, "
                              "away from its base and its top)", lambda v: None if not v or (
                                  len(v) == 2 and 0 <= v[0] < v[1] <= 1) else
                              "must be [f1, f2] with 0 <= f1 < f2 <= 1, or []")
    species: str = key(str, "", "", "only the particles of this species ('': all; "
                       "mixing_index: the species whose fraction is sampled)")
    region_lo: list = key(list, [], "m", "lower corner of the probe's box ([]: none)",
                          three_or_none)
    region_hi: list = key(list, [], "m", "upper corner of the probe's box ([]: none)",
                          three_or_none)
    radii: list = key(list, [], "m", "[r_min, r_max]: only particles at these distances "
                      "from the vertical line through the origin (a spout, an annulus)",
                      lambda v: None if not v or (len(v) == 2 and 0 <= v[0] < v[1]) else
                      "must be [r_min, r_max] with 0 <= r_min < r_max, or []")
    cell: float = key(float, 0.0, "m", "mixing_index: edge of its sampling cells (0: 5 "
                      "largest diameters)", non_negative)


@dataclass
class BedScene:
    """A validated bed scene; `base` is the folder its relative paths start from,
    `source` the TOML tables it was read from (quick and --set applied: what a resumed
    run reads again)."""

    scene: SceneTable
    vessel: Vessel
    boundaries: list[Boundary]
    species: list[Species]
    fill: Fill
    settle: Settle
    contact: Contact
    materials: list[MaterialTable]
    gas: Gas | None
    run: Run
    output: Output
    probes: list[Probe]
    base: Path = Path(".")
    source: dict = dataclasses.field(default_factory=dict)  # the tables it was read from

    def as_dict(self) -> dict:
        """Plain data (what scene.json holds)."""
        out = dataclasses.asdict(self)
        out["base"] = str(self.base)
        return out

    def boundary(self, group: str) -> Boundary:
        return next(b for b in self.boundaries if b.group == group)


#: Table name -> dataclass, in the order the schema page lists them ([[...]]: arrays).
TABLES = {"scene": SceneTable, "vessel": Vessel, "[[boundaries]]": Boundary,
          "[[species]]": Species, "fill": Fill, "settle": Settle, "contact": Contact,
          "gas": Gas, "run": Run, "output": Output, "[[probes]]": Probe, "study": Study}

__all__ = ["BedScene", "Boundary", "Contact", "Fill", "Gas", "Output", "Probe", "Run",
           "SceneTable", "Settle", "Species", "Study", "TABLES", "Vessel"]
