"""The tables of the fluidised-bed study's scene (`kind = "fluidised_bed"`, the
paper's box), and those both kinds of scene share: the contact law, the gas model and
the materials. Each table is a dataclass whose fields carry their scene keys
(gasgrain.tables): the run reads `scene.gas.gas_dt`, load checks every key once, and
the schema page is printed from the same declarations."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from gasgrain.scene_schema import (PER_INFLOW, coarse_pairs, fraction, names_list,
                                   non_negative, pair_overrides, positive, positive_each,
                                   positive_list, positive_numbers, restitution,
                                   stable_dt_fraction, three_positive, three_whole)
from gasgrain.tables import REQUIRED, key, keys_of


@dataclass
class StudyTable:
    kind: str = key(str, "fluidised_bed", "", "what the scene runs: 'fluidised_bed' (the paper's "
                    "study, this page) or 'bed' (any vessel and bed: docs/guide/bed_scenes.md)",
                    choices=("fluidised_bed", "bed"))
    study: str = key(str, "demo", "", "preset of cases and inflows: 'quick' (a packed and a "
                     "lifted inflow, 0.15 s each: a few minutes), 'demo' (reduced, <= 15 min "
                     "on 2 cores) or 'full' (the paper's whole matrix); keys of [cases] "
                     "override it", choices=("quick", "demo", "full"))
    quick: bool = key(bool, False, "", "true: the 'quick' preset, whatever study says (as "
                      "`--set quick=true` gives every shipped scene its quick mode)")


@dataclass
class BoxVessel:
    size: list = key(list, [0.102, 0.306, 0.102], "m", "box edge lengths x, y (up), z",
                     three_positive)
    cells: list = key(list, [10, 30, 10], "", "gas cells along x, y, z", three_whole)
    fill_fraction: float = key(float, 2.0 / 3.0, "", "rain fill until this fraction of the "
                               "height", fraction)
    wall_material: str = key(str, "", "", "material of the walls (a [[materials]] name; '': "
                             "the first material)")
    mesh: str = key(str, "", "", "a gmsh .msh of the box for the gas, with boundary groups "
                    "'inlet', 'outlet', 'walls' (relative to the scene file); '' meshes the "
                    "box with hexahedra of vessel.cells")
    top: str = key(str, "lid", "", "the box's top for the particles: 'lid' keeps them in, "
                   "'open' removes and counts those that rise out", choices=("lid", "open"))


@dataclass
class Composition:
    """[particles]: what the bed is made of."""

    density: float = key(float, 1000.0, "kg/m^3", "particle density rho_p (without [[materials]])",
                         positive)
    materials: list = key(list, [], "", "the [[materials]] the bed is made of (default: the "
                          "first)", names_list, numbers=False)
    fractions: list = key(list, [], "", "number fraction of each of particles.materials, "
                          "assigned at random as the bed is rained in (default: equal)",
                          positive_list)


@dataclass
class Contact:
    model: str = key(str, "linear", "", "contact law: 'linear' (spring-dashpot, Eq. 6-7; "
                     "materials set stiffness) or 'hertz_mindlin' (materials set "
                     "youngs_modulus, poisson_ratio)", choices=("linear", "hertz_mindlin"))
    rolling: str = key(str, "none", "", "rolling resistance: 'none', 'constant' (constant "
                       "directional torque mu_r R* F_n) or 'epsd' (elastic-plastic spring-"
                       "dashpot)", choices=("none", "constant", "epsd"))
    impact_velocity: float = key(float, 1.0, "m/s", "hertz_mindlin: the largest impact speed "
                                 "expected; the contact time and the DEM step are taken at it",
                                 positive)
    rolling_damping: float = key(float, 0.3, "", "epsd: viscous part, fraction of critical",
                                 non_negative)
    pairs: list = key(list, [], "", "per-pair values replacing the mixed ones (harmonic "
                      "means), e.g. [{materials = ['glass', 'steel'], restitution = 0.4}]",
                      pair_overrides, numbers=False)
    stiffness: float = key(float, 1.0e4, "N/m", "normal spring k (Eq. 6; without [[materials]])",
                           positive)
    restitution: float = key(float, 0.5, "", "coefficient of restitution e (without "
                             "[[materials]])", restitution)
    friction: float = key(float, 0.1, "", "Coulomb friction mu (Eq. 7; without [[materials]])",
                          non_negative)
    rotation: bool = key(bool, True, "", "with friction, the particles spin (torques "
                         "integrated); false: they slide without rolling (cheaper)")
    dt_fraction: float = key(float, 20.0, "", "DEM time step = t_c / dt_fraction",
                             stable_dt_fraction)
    overlap_limit: float = key(float, 0.25, "", "stability monitor: stop a run whose largest "
                               "overlap exceeds this fraction of a diameter", fraction)


@dataclass
class StudyContact(Contact):
    scale_contacts: bool = key(bool, False, "", "coarse grain: scale k (and so the damping) "
                               "by kappa = s^3 (Eq. 16, 20); the paper kept them unchanged")


@dataclass
class GasModel:
    """The gas and its coupling to the particles (both kinds of scene)."""

    density: float = key(float, 1.2, "kg/m^3", "gas density rho_g", positive)
    viscosity: float = key(float, 1.8e-5, "Pa s", "gas viscosity eta", positive)
    drag: str = key(str, "di_felice", "", "drag law", choices=("di_felice", "gidaspow",
                    "beetstra"))
    gas_dt: float = key(float, 2.0e-3, "s", "gas time step (rounded to whole DEM steps)",
                        positive)
    discretisation: str = key(str, "equal-order", "", "gas elements: 'equal-order' (Q1/Q1 "
                              "with PSPG/SUPG) or 'taylor-hood' (Q2/Q1, the fields eps, beta, "
                              "v_s in Q1; ~16x dearer per step on the paper's grid)",
                              choices=("equal-order", "taylor-hood"))
    pressure_gradient_force: bool = key(bool, True, "", "apply the pressure-gradient force "
                                        "-V grad p on the particles (Eq. 9)")
    hold_forces: Any = key((bool, str), "auto", "", "true: hold each particle's gas force "
                           "from one coupling to the next instead of re-evaluating the drag "
                           "with its velocity at every DEM step (the same bed errors in the "
                           "paper's bed at ~0.8x the run time, but explicit over gas_dt); "
                           "'auto': held where gas_dt <= 2 % of the particles' drag response "
                           "time at lift-off (all of the paper's beds), re-evaluated elsewhere "
                           "(fine coarse grains)", choices=(True, False, "auto"))
    filter_length: float = key(float, 0.0, "m", "smoothing length L of the exchange (solid "
                               "fraction, drag and the velocity the particles see: a kernel "
                               "of rms radius sqrt(6) L); 0: particle-centroid deposition",
                               non_negative)
    filter_diameters: float = key(float, 0.0, "", "the smoothing length in diameters of the "
                                  "largest particle (a coarse grain's own), instead of "
                                  "filter_length; from 1, cells may be smaller than the "
                                  "particles: 1 keeps a bed's top sharper, 2 makes a filled "
                                  "bed's drag independent of the cell size down to d/2 but "
                                  "spreads a free surface over ~3 L; 0: off", non_negative)
    solver: str = key(str, "auto", "", "linear solver: 'ilu' (GMRES on block ILU(0), equal "
                      "order only), 'lu' (MUMPS every step), 'lagged_lu' (GMRES on an LU kept "
                      "for refactor_every steps) or 'auto' (ilu for equal order, lagged_lu "
                      "for Taylor-Hood)", choices=("auto", "ilu", "lu", "lagged_lu"))
    refactor_every: int = key(int, 10, "", "steps between factorisations (lagged_lu)", positive)
    petsc_options: dict = key(dict, {}, "", "extra PETSc options, e.g. {ksp_rtol = 1e-8}")

    def smoothing_length(self, largest_diameter: float) -> float | None:
        """The exchange's filter length [m] for particles up to `largest_diameter`, or
        None for particle-centroid deposition."""
        length = self.filter_length or self.filter_diameters * largest_diameter
        return length or None


@dataclass
class BoxGas(GasModel):
    walls: str = key(str, "wall", "", "gas condition on the side walls", choices=("wall", "slip"))


@dataclass
class Cases:
    resolved: list = key(list, None, "m", "diameters of resolved runs (default: the preset)",
                         positive_numbers)
    coarse_grain: list = key(list, None, "m", "[d_fine, d_coarse] pairs of coarse-grain runs "
                             "(default: the preset)", coarse_pairs, numbers=False)
    inflow: list = key(list, None, "m/s", "superficial inflow velocities (default: the preset)",
                       positive_list)
    duration: Any = key(PER_INFLOW, None, "s", "simulated time per run: one number, or a "
                        "list with one per inflow (e.g. short packed runs, long fluidised "
                        "ones; default: the preset)", positive_each)
    sample_after: float = key(float, None, "s", "start of the pressure-gradient sampling "
                              "(default: the preset)", non_negative)


@dataclass
class StudyOutput:
    sample_every: float = key(float, 0.01, "s", "pressure-gradient sampling interval", positive)
    snapshot: bool = key(bool, True, "", "ParaView files and the cross-section picture at "
                         "the end of each run")
    checkpoint_every: float = key(float, 0.1, "s", "simulated time between checkpoints of a "
                                  "run (one is also written at its end)", positive)


@dataclass
class MaterialTable:
    """One [[materials]] table (name and density required; a law reads its own keys)."""

    name: str = key(str, REQUIRED, "", "the material's name, used by particles.materials, "
                    "vessel.wall_material and contact.pairs")
    density: float = key(float, REQUIRED, "kg/m^3", "particle density", positive)
    stiffness: float = key(float, None, "N/m", "linear law: normal spring k_n", positive)
    tangential_stiffness: float = key(float, None, "N/m", "linear law: k_t (default k_n)",
                                      positive)
    youngs_modulus: float = key(float, None, "Pa", "hertz_mindlin: Young's modulus E", positive)
    poisson_ratio: float = key(float, 0.3, "", "hertz_mindlin: Poisson's ratio nu",
                               lambda v: None if 0 <= v < 0.5 else "must lie in [0, 0.5)")
    restitution: float = key(float, 0.5, "", "coefficient of restitution e", restitution)
    friction: float = key(float, 0.1, "", "sliding (Coulomb) friction mu", non_negative)
    rolling_friction: float = key(float, 0.0, "", "rolling friction mu_r (torque limit "
                                  "mu_r R* F_n)", non_negative)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass
class StudyScene:
    """A validated fluidised-bed scene (gasgrain.scene.validate makes one)."""

    scene: StudyTable
    vessel: BoxVessel
    particles: Composition
    contact: StudyContact
    gas: BoxGas
    cases: Cases
    output: StudyOutput
    materials: list[MaterialTable] = field(default_factory=list)

    def as_dict(self) -> dict:
        """Plain data, {section: {key: value}} and materials as a list of tables."""
        return dataclasses.asdict(self)


#: Section name -> table, in the order the schema page lists them.
SECTIONS = {"scene": StudyTable, "vessel": BoxVessel, "particles": Composition,
            "contact": StudyContact, "gas": BoxGas, "cases": Cases, "output": StudyOutput}
#: Section name -> {key: Key}: what validation and the schema page read.
SCHEMA = {name: keys_of(cls) for name, cls in SECTIONS.items()}
MATERIAL_KEYS = keys_of(MaterialTable)
