"""Contact laws: materials, the law a simulation uses, and its per-pair coefficients.

A simulation chooses one law for all its contacts, particle-particle and
particle-wall: ``linear`` (the paper's spring-dashpot, Eq. 6-7) or ``hertz_mindlin``,
each with a rolling resistance (``none``, ``constant`` or ``epsd``). The equations and
their sources are in docs/theory/contact_law.md; the core computes every pair's
coefficients (``ContactModel.pair``) once, from the materials and the overrides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

from dem_core import _core

LAWS = {"linear": _core.NormalLaw.linear, "hertz_mindlin": _core.NormalLaw.hertz}
ROLLING = {"none": _core.RollingLaw.none, "constant": _core.RollingLaw.constant,
           "epsd": _core.RollingLaw.epsd}
#: Keys a pair override may set.
PAIR_KEYS = ("restitution", "friction", "rolling_friction", "stiffness", "tangential_stiffness")


@dataclass(frozen=True)
class Material:
    """A particle or wall material.

    density [kg/m^3]: the particles' (walls ignore it); add_particles uses it when no
        density is given.
    stiffness, tangential_stiffness [N/m]: the linear law's k_n and k_t (k_t defaults to
        k_n, as in the paper).
    youngs_modulus [Pa], poisson_ratio: the Hertz-Mindlin law's elastic constants.
    restitution e in (0, 1], friction mu >= 0 (sliding), rolling_friction mu_r >= 0 (the
        rolling torque's limit mu_r R* F_n).
    """

    name: str
    density: float | None = None
    stiffness: float | None = None
    tangential_stiffness: float | None = None
    youngs_modulus: float | None = None
    poisson_ratio: float = 0.3
    restitution: float = 0.5
    friction: float = 0.1
    rolling_friction: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"a material needs a name (a non-empty string), got {self.name!r}")
        for key, unit in (("density", "kg/m^3"), ("tangential_stiffness", "N/m")):
            value = getattr(self, key)
            if value is not None and not (value > 0 and math.isfinite(value)):
                raise ValueError(f"material {self.name!r}: {key} = {value} is invalid: it must "
                                 f"be > 0 ({unit})")

    def to_core(self) -> _core.Material:
        m = _core.Material()
        m.name = self.name
        m.stiffness = float(self.stiffness or 0.0)
        m.tangential_stiffness = float(self.tangential_stiffness or 0.0)
        m.youngs_modulus = float(self.youngs_modulus or 0.0)
        m.poisson_ratio = float(self.poisson_ratio)
        m.restitution = float(self.restitution)
        m.friction = float(self.friction)
        m.rolling_friction = float(self.rolling_friction)
        return m


@dataclass(frozen=True)
class ContactModel:
    """The contact law of a simulation and its materials.

    materials: one or more Material; particles and walls name theirs (default: the first).
    law: "linear" (needs each material's stiffness) or "hertz_mindlin" (needs
        youngs_modulus and poisson_ratio).
    rolling: "none", "constant" (constant directional torque) or "epsd" (elastic-plastic
        spring-dashpot); both need sliding friction and rotation.
    pairs: {(name_a, name_b): {key: value}} replaces the mixed coefficients of a pair
        (keys: restitution, friction, rolling_friction, stiffness, tangential_stiffness).
        Without an override a pair takes the harmonic mean 2xy/(x+y) of the two values.
    wall_material: the walls' material when a wall names none (default: the first).
    impact_velocity [m/s]: the largest normal impact speed the scene expects; the Hertz
        contact time, and so the default time step, are taken at it.
    rolling_damping: the EPSD law's viscous part, a fraction of critical damping.
    tangential_damping_ratio: the linear law's C_t / C_n (1: the paper's).
    """

    materials: Sequence[Material] = (Material("default", stiffness=1.0e4),)
    law: str = "linear"
    rolling: str = "none"
    pairs: Mapping[tuple[str, str], Mapping[str, float]] = field(default_factory=dict)
    wall_material: str | None = None
    impact_velocity: float = 1.0
    rolling_damping: float = 0.3
    tangential_damping_ratio: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "materials", tuple(self.materials))
        if not self.materials or not all(isinstance(m, Material) for m in self.materials):
            raise ValueError("contact: materials must be one or more Material(...)")
        names = [m.name for m in self.materials]
        if len(set(names)) != len(names):
            raise ValueError(f"contact: material names must be unique, got {names}")
        for key, value, choices in (("law", self.law, LAWS), ("rolling", self.rolling, ROLLING)):
            if value not in choices:
                raise ValueError(f"contact: {key} = {value!r} is unknown; use one of {sorted(choices)}")
        if not (self.impact_velocity > 0 and math.isfinite(self.impact_velocity)):
            raise ValueError(f"contact: impact_velocity = {self.impact_velocity} is invalid: it "
                             f"must be > 0 (m/s), the largest impact speed the scene expects")
        needs = {"linear": ("stiffness",), "hertz_mindlin": ("youngs_modulus",)}[self.law]
        for m in self.materials:
            for key in needs:
                if getattr(m, key) is None:
                    raise ValueError(f"material {m.name!r} has no {key}: the {self.law} law needs "
                                     f"each material's {key} ({'N/m' if key == 'stiffness' else 'Pa'})")
        for pair, values in self.pairs.items():
            if len(pair) != 2:
                raise ValueError(f"contact: a pair override needs two material names, got {pair!r}")
            for name in pair:
                self.material_index(name)
            unknown = set(values) - set(PAIR_KEYS)
            if unknown:
                raise ValueError(f"contact: pair {tuple(pair)} sets {sorted(unknown)}; a pair may "
                                 f"set {list(PAIR_KEYS)}")
        object.__setattr__(self, "_table", _core.MaterialTable(self.to_core()))

    def material_index(self, name: str | None) -> int:
        """Row of `name` in the materials (None: the first)."""
        if name is None:
            return 0
        for k, m in enumerate(self.materials):
            if m.name == name:
                return k
        raise ValueError(f"material {name!r} is not defined; the materials are "
                         f"{[m.name for m in self.materials]}")

    def to_core(self) -> _core.ContactSettings:
        s = _core.ContactSettings()
        s.law = LAWS[self.law]
        s.rolling = ROLLING[self.rolling]
        s.tangential_damping_ratio = float(self.tangential_damping_ratio)
        s.rolling_damping = float(self.rolling_damping)
        s.materials = [m.to_core() for m in self.materials]
        s.wall_material = self.material_index(self.wall_material)
        overrides = []
        for (a, b), values in self.pairs.items():
            o = _core.PairOverride()
            o.a, o.b = self.material_index(a), self.material_index(b)
            for key, value in values.items():
                setattr(o, key, float(value))
            overrides.append(o)
        s.overrides = overrides
        return s  # validated by the core's MaterialTable (errors name material and field)

    def pair(self, a: str | None = None, b: str | None = None) -> dict[str, float]:
        """The coefficients the core uses for the pair of materials a and b."""
        c = self._table.pair(self.material_index(a), self.material_index(b))
        return {"effective_youngs_modulus": c.e_star, "effective_shear_modulus": c.g_star,
                "restitution": c.restitution, "friction": c.friction,
                "rolling_friction": c.rolling_friction, "stiffness": c.kn,
                "tangential_stiffness": c.kt, "damping": c.damping}

    @property
    def friction_on(self) -> bool:
        """Some pair has sliding friction (else no torques, rotation or history)."""
        return bool(self._table.any_friction)

    def contact_time(self, m_eff: float, r_eff: float | None = None, a: str | None = None,
                     b: str | None = None, impact_velocity: float | None = None) -> float:
        """Duration t_c [s] of a contact of effective mass m_eff [kg] and radius r_eff [m]
        between materials a and b: linear, independent of r_eff and the speed; Hertz, at
        impact_velocity (default: the model's)."""
        c = self._table.pair(self.material_index(a), self.material_index(b))
        if self.law == "linear":
            return _core.contact_duration(m_eff, c.kn, _core.damping_ratio_for_restitution(c.restitution))
        if r_eff is None:
            raise ValueError("the Hertz contact time needs the effective radius r_eff")
        v = self.impact_velocity if impact_velocity is None else impact_velocity
        return _core.hertz_contact_duration(m_eff, r_eff, c.e_star, c.damping, v)

    def rayleigh_time(self, radius: float, density: float, material: str | None = None) -> float:
        """Rayleigh-wave time pi r sqrt(rho/G) / (0.1631 nu + 0.8766) of a sphere [s]
        (Hertz-Mindlin: the other bound on the time step)."""
        m = self.materials[self.material_index(material)]
        shear = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio))
        return math.pi * radius * math.sqrt(density / shear) / (0.1631 * m.poisson_ratio + 0.8766)


@dataclass(frozen=True)
class ContactLaw:
    """One material under the linear spring-dashpot with Coulomb-capped incremental
    tangential spring (paper Eq. 6-7): the paper's law, as a ContactModel shorthand.

    stiffness: normal spring k_n [N/m].
    restitution: normal coefficient of restitution e in (0, 1]. The damping
        C_n = 2 zeta sqrt(m_eff k_n) is chosen so that the law *with the normal force
        clamped at zero* (no attraction) rebounds with exactly e; the classic formula
        zeta = -ln e / sqrt(pi^2 + ln^2 e) ignores the clamp and would give e = 0.55
        for a requested 0.5.
    friction: Coulomb coefficient mu; 0 switches tangential forces, history and
        rotation off entirely.
    tangential_stiffness: k_t [N/m]; defaults to k_n (the paper uses one k).
    tangential_damping_ratio: C_t / C_n (default 1: equal damping, as in the paper's
        SPA reference).
    """

    stiffness: float = 1.0e4
    restitution: float = 0.5
    friction: float = 0.1
    tangential_stiffness: float | None = None
    tangential_damping_ratio: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "_model", ContactModel(
            [Material("default", stiffness=self.stiffness,
                      tangential_stiffness=self.tangential_stiffness,
                      restitution=self.restitution, friction=self.friction)],
            tangential_damping_ratio=self.tangential_damping_ratio))

    def model(self) -> ContactModel:
        """This law as a one-material ContactModel."""
        return self._model

    @property
    def damping_ratio(self) -> float:
        """zeta = C_n / (2 sqrt(m_eff k_n)) realising the restitution."""
        return _core.damping_ratio_for_restitution(self.restitution)

    def damping(self, m_eff: float) -> float:
        """Normal damping coefficient C_n [N s/m] for effective mass m_eff [kg]."""
        return 2.0 * self.damping_ratio * math.sqrt(m_eff * self.stiffness)

    def contact_time(self, m_eff: float) -> float:
        """Duration t_c [s] of a contact with effective mass m_eff (no-attraction law)."""
        return _core.contact_duration(m_eff, self.stiffness, self.damping_ratio)
