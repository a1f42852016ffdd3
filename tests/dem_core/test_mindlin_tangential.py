"""Mindlin's tangential stiffness and the Coulomb limit of the Hertz-Mindlin law.

Reference: two elastic spheres pressed together with overlap d touch over a circle of
radius a = sqrt(R* d); a small tangential displacement s without slip is resisted by
F_t = 8 G* a s (Mindlin 1949, J. Appl. Mech. 16:259; no-slip form, Di Renzo & Di Maio 2004,
Chem. Eng. Sci. 59:525), G* = 1/((2 - nu_1)/G_1 + (2 - nu_2)/G_2). The force cannot exceed
mu F_n, F_n = (4/3) E* sqrt(R*) d^(3/2); after sliding, reversing the motion unloads it
with the same stiffness (the incremental spring sticks again). Mixing enters: a soft
(E = 5 MPa, nu = 0.45, mu = 0.4) sphere on a hard (70 MPa, nu = 0.2, mu = 0.6) one or on a
hard wall; mu = 2 (0.4)(0.6)/1.0 = 0.48.

Holding the contact: gravity off, rotation off, e = 1 (no damping) and a density of
1e12 kg/m^3, so that a step's kick (F dt / m ~ 3e-14 m/s, 1e-11 of the slowest imposed
velocity) leaves the imposed motion and the overlap d = 1e-5 m unchanged; the
displacement is read from the positions. Tolerances are stated per test with what was measured.
"""

import numpy as np
import pytest

from dem_core import ContactModel, Material, Simulation
from tests.support.contact_cases import (effective_shear, effective_youngs, harmonic_mean,
                                         hertz_stiffness, sphere_mass, tsuji_eta)

SOFT = {"youngs_modulus": 5.0e6, "poisson_ratio": 0.45, "friction": 0.4}
HARD = {"youngs_modulus": 7.0e7, "poisson_ratio": 0.2, "friction": 0.6}
R_SOFT, R_HARD = 0.005, 0.004
DENSITY = 1.0e12
OVERLAP = 1.0e-5
DT = 1.0e-6
MU = harmonic_mean(SOFT["friction"], HARD["friction"])
E_STAR = effective_youngs(SOFT["youngs_modulus"], SOFT["poisson_ratio"],
                          HARD["youngs_modulus"], HARD["poisson_ratio"])
G_STAR = effective_shear(SOFT["youngs_modulus"], SOFT["poisson_ratio"],
                         HARD["youngs_modulus"], HARD["poisson_ratio"])


def held_contact(geometry, restitution=1.0, density=DENSITY):
    """(sim, r_eff, moving row, tangential axis): the contact at OVERLAP, nothing moving."""
    model = ContactModel([Material("soft", density=density, restitution=restitution, **SOFT),
                          Material("hard", density=density, restitution=restitution, **HARD)],
                         law="hertz_mindlin", wall_material="hard")
    sim = Simulation(model, gravity=(0.0, 0.0, 0.0), dt=DT, rotation=False)
    if geometry == "wall":
        sim.add_plane((0, 0, 0), (0, 0, 1), material="hard")
        sim.add_particles([[0, 0, R_SOFT - OVERLAP]], R_SOFT, material="soft")
        return sim, R_SOFT, 0, 0
    sim.add_particles([[0, 0, 0]], R_SOFT, material="soft")
    sim.add_particles([[R_SOFT + R_HARD - OVERLAP, 0, 0]], R_HARD, material="hard")
    return sim, R_SOFT * R_HARD / (R_SOFT + R_HARD), 1, 1


def contact_state(sim, geometry, r_eff):
    """(overlap, unit normal on the soft sphere, displacement of the soft sphere relative
    to its partner along the tangent, force on the soft sphere) from the positions."""
    x = sim.positions
    if geometry == "wall":
        normal = np.array([0.0, 0.0, 1.0])
        overlap = R_SOFT - x[0, 2]
        rel = x[0].copy()
    else:
        d = x[0] - x[1]
        normal = d / np.linalg.norm(d)
        overlap = R_SOFT + R_HARD - np.linalg.norm(d)
        rel = d + (R_SOFT + R_HARD - OVERLAP) * np.array([1.0, 0.0, 0.0])  # d - d(0)
    return overlap, normal, rel, sim.forces[0].copy()


def move(sim, row, axis, speed, steps):
    v = np.zeros(3)
    v[axis] = speed
    for _ in range(steps):
        sim.velocities[row] = v
        sim.step(1)
        yield


@pytest.mark.parametrize("geometry", ["wall", "pair"])
def test_small_displacement_stiffness_is_8_g_star_a(geometry):
    """10 steps of 1e-3 of the sliding displacement each: F_t / s = 8 G* a at every step,
    and F_n = K d^(3/2). Measured: wall exact (0), pair 7e-12 (F_t: the kicks move the
    soft sphere, 1e-11 of the motion) and 7e-16 (F_n); bound 1e-9 (the pair's overlap
    changes by s^2/(2 L) = 1e-13 of d)."""
    sim, r_eff, row, axis = held_contact(geometry)
    sim.step(0)
    k_t = 8.0 * G_STAR * np.sqrt(r_eff * OVERLAP)
    f_n = hertz_stiffness(E_STAR, r_eff) * OVERLAP ** 1.5
    slip = MU * f_n / k_t
    for _ in move(sim, row, axis, 1e-3 * slip / DT, 10):
        overlap, normal, rel, force = contact_state(sim, geometry, r_eff)
        tangential = force - force.dot(normal) * normal
        s = rel - rel.dot(normal) * normal
        k_now = 8.0 * G_STAR * np.sqrt(r_eff * overlap)
        assert force.dot(normal) == pytest.approx(hertz_stiffness(E_STAR, r_eff) * overlap ** 1.5,
                                                  rel=1e-9)
        assert tangential == pytest.approx(-k_now * s, rel=1e-9, abs=1e-12 * k_now * slip)
    assert np.linalg.norm(s) == pytest.approx(1e-2 * slip, rel=1e-6)


@pytest.mark.parametrize("geometry", ["wall", "pair"])
def test_coulomb_limit_and_unloading(geometry):
    """Displaced by 3 x the sliding displacement mu F_n / k_t (300 steps of 1 %): from the
    slip on, |F_t| = mu F_n with F_n = K d^(3/2) at the current overlap (measured 0 on the
    wall, 4e-16 for the pair, 199 sliding steps; bound 1e-9). Then 10 steps back by 1 %
    each: the spring left at the cap, |F_t| / k_t, shortens by the displacement and the
    force is k_t times it, with k_t = 8 G* a at the overlap then (the pair's overlap
    changes by s^2/(2 L), 1e-3 of d, while it slides). Measured: unloading 8e-16 (wall),
    3.6e-9 (pair), bound 1e-6; the displacement back, 2e-13 (wall) and 1.0e-6 (pair: the
    turn of its normal, (s/L)^2 = 2e-6), bound 1e-5."""
    sim, r_eff, row, axis = held_contact(geometry)
    sim.step(0)
    k_t = 8.0 * G_STAR * np.sqrt(r_eff * OVERLAP)
    slip = MU * hertz_stiffness(E_STAR, r_eff) * OVERLAP ** 1.5 / k_t
    sliding = 0
    for _ in move(sim, row, axis, 1e-2 * slip / DT, 300):
        overlap, normal, rel, force = contact_state(sim, geometry, r_eff)
        f_n = force.dot(normal)
        assert f_n == pytest.approx(hertz_stiffness(E_STAR, r_eff) * overlap ** 1.5, rel=1e-9)
        f_t = np.linalg.norm(force - f_n * normal)
        if np.linalg.norm(rel - rel.dot(normal) * normal) > 1.01 * slip:
            sliding += 1
            assert f_t == pytest.approx(MU * f_n, rel=1e-9)
        else:
            assert f_t <= MU * f_n * (1 + 1e-12)
    assert sliding > 150
    overlap, normal, rel_before, before = contact_state(sim, geometry, r_eff)
    k_before = 8.0 * G_STAR * np.sqrt(r_eff * overlap)
    spring = np.linalg.norm(before - before.dot(normal) * normal) / k_before
    for _ in move(sim, row, axis, -1e-2 * slip / DT, 10):
        pass
    overlap, normal, rel, after = contact_state(sim, geometry, r_eff)
    back = rel - rel_before
    back = np.linalg.norm(back - back.dot(normal) * normal)
    assert back == pytest.approx(0.1 * slip, rel=1e-5)
    k_after = 8.0 * G_STAR * np.sqrt(r_eff * overlap)  # the pair's overlap moved by 6e-5
    f_t = np.linalg.norm(after - after.dot(normal) * normal)
    assert f_t == pytest.approx(k_after * (spring - back), rel=1e-6)


@pytest.mark.parametrize("geometry", ["wall", "pair"])
def test_normal_and_tangential_damping_of_the_tsuji_form(geometry):
    """e = 0.5, density 2500 kg/m^3, evaluated at the state (no time passes, the spring is
    0): the soft sphere approaching at 1 mm/s and sliding at 0.1 mm/s feels
    F_n = K d^(3/2) + eta sqrt(m* S_n) |v_n|, S_n = 2 E* a, and F_t = -eta sqrt(m* k_t) v_t,
    k_t = 8 G* a (Tsuji et al. 1992, Powder Technol. 71:239), with eta = 0.46607 found here
    from the scaled impact for e = 0.5 (its error 1e-5). Measured: both damping forces
    1.05e-5 off, the difference between this eta and the code's; bound 5e-5."""
    rho = 2500.0
    sim, r_eff, _, _ = held_contact(geometry, restitution=0.5, density=rho)
    sim.step(0)
    m_soft = sphere_mass(R_SOFT, rho)
    if geometry == "wall":
        m_eff, v, v_n, v_t = m_soft, np.array([1e-4, 0.0, -1e-3]), 1e-3, np.array([1e-4, 0, 0])
    else:
        m_hard = sphere_mass(R_HARD, rho)
        m_eff = m_soft * m_hard / (m_soft + m_hard)
        v, v_n, v_t = np.array([1e-3, 1e-4, 0.0]), 1e-3, np.array([0, 1e-4, 0])
    sim.velocities[0] = v
    sim.invalidate()
    sim.step(0)
    overlap, normal, _, force = contact_state(sim, geometry, r_eff)
    a = np.sqrt(r_eff * overlap)
    eta = tsuji_eta(0.5)
    elastic = hertz_stiffness(E_STAR, r_eff) * overlap ** 1.5
    damping = eta * np.sqrt(m_eff * 2 * E_STAR * a) * v_n  # 5 % (wall), 3.5 % (pair) of F_n
    assert force.dot(normal) - elastic == pytest.approx(damping, rel=5e-5)
    f_n = elastic + damping
    c_t = eta * np.sqrt(m_eff * 8 * G_STAR * a)
    assert np.linalg.norm(c_t * v_t) < MU * f_n  # below the cap
    tangential = force - force.dot(normal) * normal
    assert tangential == pytest.approx(-c_t * v_t, rel=5e-5, abs=1e-16 * c_t)
