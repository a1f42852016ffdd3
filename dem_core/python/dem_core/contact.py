"""The contact law shared by particle-particle and particle-wall contacts (paper Eq. 6-7)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from dem_core import _core


@dataclass(frozen=True)
class ContactLaw:
    """Linear spring-dashpot with Coulomb-capped incremental tangential spring.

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
        self.to_core().validate()  # raises ValueError naming the field

    def to_core(self) -> _core.ContactParams:
        p = _core.ContactParams()
        p.kn = float(self.stiffness)
        p.kt = float(self.stiffness if self.tangential_stiffness is None
                     else self.tangential_stiffness)
        p.restitution = float(self.restitution)
        p.friction = float(self.friction)
        p.tangential_damping_ratio = float(self.tangential_damping_ratio)
        return p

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
