"""Packed-bed and fluidisation correlations of the paper, in their physical form.

The paper's Eq. 33-34 are printed with the packing (solid) fraction where the void
fraction belongs (docs/theory/equations.md). Written with the bed's void fraction
eps_v = 1 - phi (phi the bulk solid fraction, Table 2's eps_b), they read

  Ergun (Eq. 33):     -dp/dy = 150 eta (1 - eps_v)^2 U / (eps_v^3 d^2)
                               + 1.75 rho_g (1 - eps_v) U^2 / (eps_v^3 d),
  lift-off (Eq. 34):  -dp/dy = (1 - eps_v) (rho_p - rho_g) g,

the second being the buoyant weight of the bed per unit height and area. U is the
superficial (inflow) velocity. Wen & Yu (1966): Re_mf = sqrt(33.7^2 + 0.0408 Ar)
- 33.7 with Ar = rho_g (rho_p - rho_g) g d^3 / eta^2.
"""

from __future__ import annotations

import math

G = 9.81  # [m/s^2]


def ergun_gradient(void: float, u: float, d: float, rho_g: float, eta: float) -> float:
    """-dp/dy of a packed bed [Pa/m] (Eq. 33 with the void fraction)."""
    solid = 1.0 - void
    return (150.0 * eta * solid ** 2 * u / (void ** 3 * d ** 2)
            + 1.75 * rho_g * solid * u ** 2 / (void ** 3 * d))


def liftoff_gradient(void: float, rho_p: float, rho_g: float, g: float = G) -> float:
    """-dp/dy that carries the bed's buoyant weight [Pa/m] (Eq. 34)."""
    return (1.0 - void) * (rho_p - rho_g) * g


def ergun_liftoff_velocity(void: float, d: float, rho_p: float, rho_g: float, eta: float,
                           g: float = G) -> float:
    """Superficial velocity where Ergun's gradient reaches the lift-off line [m/s]:
    the positive root of a U + b U^2 = G."""
    solid = 1.0 - void
    a = 150.0 * eta * solid ** 2 / (void ** 3 * d ** 2)
    b = 1.75 * rho_g * solid / (void ** 3 * d)
    target = liftoff_gradient(void, rho_p, rho_g, g)
    return (-a + math.sqrt(a * a + 4.0 * b * target)) / (2.0 * b)


def wen_yu_velocity(d: float, rho_p: float, rho_g: float, eta: float, g: float = G) -> float:
    """Minimum fluidisation velocity of Wen & Yu (1966) [m/s]."""
    archimedes = rho_g * (rho_p - rho_g) * g * d ** 3 / eta ** 2
    reynolds = math.sqrt(33.7 ** 2 + 0.0408 * archimedes) - 33.7
    return reynolds * eta / (rho_g * d)
