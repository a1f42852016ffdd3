"""Head-on Hertz impacts, sphere-sphere and sphere-wall, against Hertz theory.

Reference (tests/support/contact_cases.py, computed without the code under test):
undamped, t_c = C (m*/K)^(2/5) v^(-1/5) with C = 2 (5/4)^(2/5) int_0^1 du/sqrt(1 - u^(5/2))
= 3.21807 by quadrature, K = (4/3) E* sqrt(R*), F_max = K d_max^(3/2),
d_max = (5 m* v^2 / (4 K))^(2/5) (Johnson 1985, Contact Mechanics, sec. 11.4). With Tsuji
damping the scaled impact depends on eta alone, so the rebound must equal the requested
e at every speed; duration and peak force follow from the scaled equation integrated
here. The two materials differ in E, nu and density (glass 2 mm on steel 3 mm, glass on a
steel wall), so E*, R* and m* all mix. The contact lasts while the force is non-zero:
counted in steps with a non-zero force on the sphere (one step of uncertainty). Gravity
off. Resolutions, measured errors and bounds are in each test's docstring.
"""

import math

import numpy as np
import pytest

from dem_core import ContactModel, Material, Simulation
from dem_core.simulation import rebound_error_bound
from tests.support.contact_cases import (effective_youngs, harmonic_mean, hertz_elastic_impact,
                                         hertz_stiffness, sphere_mass, tsuji_impact)

GLASS = {"density": 2500.0, "youngs_modulus": 6.3e10, "poisson_ratio": 0.22}
STEEL = {"density": 7800.0, "youngs_modulus": 2.0e11, "poisson_ratio": 0.29}
R_GLASS, R_STEEL = 0.002, 0.003
M_GLASS, M_STEEL = sphere_mass(R_GLASS, GLASS["density"]), sphere_mass(R_STEEL, STEEL["density"])
E_STAR = effective_youngs(GLASS["youngs_modulus"], GLASS["poisson_ratio"],
                          STEEL["youngs_modulus"], STEEL["poisson_ratio"])
#: (m*, R*) of the glass-steel pair and of a glass sphere on the steel wall
GEOMETRY = {"pair": (M_GLASS * M_STEEL / (M_GLASS + M_STEEL),
                     R_GLASS * R_STEEL / (R_GLASS + R_STEEL)),
            "wall": (M_GLASS, R_GLASS)}
SPEEDS = [0.1, 1.0, 10.0]


def make_model(e_glass, e_steel=None, pairs=None):
    glass = Material("glass", restitution=e_glass, friction=0.3, **GLASS)
    steel = Material("steel", restitution=e_glass if e_steel is None else e_steel, friction=0.3,
                     **STEEL)
    return ContactModel([glass, steel], law="hertz_mindlin", wall_material="steel",
                        pairs=pairs or {})


def theory(geometry):
    """(m*, K) of the geometry."""
    m_eff, r_eff = GEOMETRY[geometry]
    return m_eff, hertz_stiffness(E_STAR, r_eff)


def impacts(model, cases, dt):
    """Head-on impacts, all in one simulation (a Hertz model's damping table is built per
    simulation): cases are (geometry, speed v, phase), the contact starting `phase` of a
    step into the first step. Returns per case (restitution, duration [s], peak force [N])."""
    sim = Simulation(model, gravity=(0.0, 0.0, 0.0), dt=dt)
    sim.add_plane((0, 0, 0), (0, 0, 1), material="steel")
    first = []
    for k, (geometry, v, phase) in enumerate(cases):
        gap, y = phase * v * dt, 0.02 * k
        first.append(sim.n_particles)
        if geometry == "pair":  # well above the plane
            sim.add_particles([[-R_GLASS - gap, y, 0.05]], R_GLASS, velocities=[[v, 0, 0]],
                              material="glass")
            sim.add_particles([[R_STEEL, y, 0.05]], R_STEEL, material="steel")
        else:
            sim.add_particles([[0.05, y, R_GLASS + gap]], R_GLASS, velocities=[[0, 0, -v]],
                              material="glass")
    first = np.array(first)
    in_contact, peak = np.zeros(len(cases), int), np.zeros(len(cases))
    ended = np.zeros(len(cases), bool)
    while not ended.all():
        sim.step(1)
        force = np.linalg.norm(sim.forces[first], axis=1)
        touching = force > 0.0
        in_contact += touching
        peak = np.maximum(peak, force)
        ended |= (in_contact > 0) & ~touching
    vel = sim.velocities
    out = []
    for k, (geometry, v, _) in enumerate(cases):
        i = first[k]
        separating = vel[i + 1, 0] - vel[i, 0] if geometry == "pair" else vel[i, 2]
        out.append((separating / v, in_contact[k] * dt, peak[k]))
    return out


#: every geometry at every speed, the contact starting at three phases of a step
CASES = [(geometry, v, phase) for geometry in ("pair", "wall") for v in SPEEDS
         for phase in (0.0, 0.3, 0.7)]


def fine_step():
    """t_c/1000 of the shortest impact (10 m/s), from the undamped formula here."""
    return min(hertz_elastic_impact(*theory(g), 10.0)["duration"] for g in GEOMETRY) / 1000.0


def test_elastic_duration_and_peak_force():
    """e = 1, dt = t_c/1000 of the 10 m/s impacts (t_c/2500 at 0.1 m/s), 18 impacts.
    Duration: counted in steps, so within one step (1e-3 at 10 m/s; measured worst
    1.0e-3, at 10 m/s, phase 0); bound 1.5e-3. Peak force and rebound: Verlet's error is
    O((dt/t_c)^2) ~ 1e-6 and sampling the peak at steps misses (pi dt/t_c)^2/2 ~ 5e-6 at
    most: measured worst 7e-7 (force), 2e-8 (rebound); bounds 1e-5 and 1e-6."""
    dt = fine_step()
    results = impacts(make_model(1.0), CASES, dt)
    for (geometry, v, phase), (e, duration, peak) in zip(CASES, results):
        ref = hertz_elastic_impact(*theory(geometry), v)
        assert duration == pytest.approx(ref["duration"], rel=1.5e-3), (geometry, v, phase)
        assert peak == pytest.approx(ref["force"], rel=1e-5), (geometry, v, phase)
        assert e == pytest.approx(1.0, rel=1e-6), (geometry, v, phase)


@pytest.mark.parametrize("e", [0.3, 0.6, 0.9])
def test_damped_impacts_rebound_with_the_requested_e_at_every_speed(e):
    """Both materials at e, 18 impacts (0.1, 1, 10 m/s; pair and wall; three onset
    phases), dt = t_c/1000 of the 10 m/s impacts. The rebound must be e at every speed
    (Tsuji's form: e independent of v); the duration and peak force those of the scaled
    damped impact integrated here. The errors are first order in dt/t_c (the damping
    sees half-step velocities): measured worst rebound 7.3e-4, 1.6e-4, 1.4e-5 for
    e = 0.3, 0.6, 0.9 (at t_c/100: 8.3e-3, 1.9e-3, 2.9e-4, ten times more); duration
    within one step (measured worst 1.2e-3); peak force 1.2e-3, 3.7e-4, 7.5e-5. Bounds
    2e-3 for all three."""
    ref = tsuji_impact(e)
    results = impacts(make_model(e), CASES, fine_step())
    for (geometry, v, phase), (measured, duration, peak) in zip(CASES, results):
        m_eff, k = theory(geometry)
        t0 = (m_eff / k) ** 0.4 * v ** -0.2
        f0 = k * (m_eff * v * v / k) ** 0.6
        assert measured == pytest.approx(e, rel=2e-3), (geometry, v, phase)
        assert duration == pytest.approx(ref["duration"] * t0, rel=2e-3), (geometry, v, phase)
        assert peak == pytest.approx(ref["force"] * f0, rel=2e-3), (geometry, v, phase)


@pytest.mark.parametrize("e", [0.6, 1.0])
@pytest.mark.parametrize("geometry", ["pair", "wall"])
def test_contact_time_of_the_model(geometry, e):
    """model.contact_time against the undamped formula (e = 1) and the damped scaled
    duration (e = 0.6), at 1 and 10 m/s. Measured 4e-11 (e = 1) and 1.6e-6 (e = 0.6: the
    reference's own integration error, 2e-6); bound 1e-5."""
    m_eff, r_eff = GEOMETRY[geometry]
    k = hertz_stiffness(E_STAR, r_eff)
    model = make_model(e)
    for v in (1.0, 10.0):
        ref = tsuji_impact(e)["duration"] * (m_eff / k) ** 0.4 * v ** -0.2
        got = model.contact_time(m_eff, r_eff, "glass", "steel", impact_velocity=v)
        assert got == pytest.approx(ref, rel=1e-5)


@pytest.mark.parametrize("e, bound", [(0.3, 0.05), (0.6, 0.015), (0.9, 0.003)])
def test_a_step_of_a_twentieth_of_the_contact_time(e, bound):
    """dt = t_c/20 (the default fraction; the automatic step is also held below 0.2 of
    the smallest particle's Rayleigh time, which for these stiff materials is the smaller:
    t_c/27), glass on steel at 1 m/s, contact onsets at ten phases of a step (the scaled
    impact, so the error, is the same on the wall: measured identical). Measured: rebound
    off by up to 3.9 % (e = 0.3), 1.0 % (0.6), 0.21 % (0.9); the duration within one step
    (5 %). Bounds 5 %, 1.5 %, 0.3 % and 1.2 steps. The worst error lies under the bound
    the time-step warning uses, rebound_error_bound (0.40 (dt/t_c)(1 - e)/e: 4.7 %,
    1.3 %, 0.22 %), and above half of it (the warning is not idle)."""
    m_eff, k = theory("pair")
    t_c = tsuji_impact(e)["duration"] * (m_eff / k) ** 0.4
    cases = [("pair", 1.0, phase) for phase in np.linspace(0.0, 0.9, 10)]
    results = impacts(make_model(e), cases, t_c / 20.0)
    for (_, _, phase), (measured, duration, _) in zip(cases, results):
        assert measured == pytest.approx(e, rel=bound), phase
        assert abs(duration - t_c) <= 1.2 * t_c / 20.0, phase
    worst = max(abs(measured / e - 1.0) for measured, _, _ in results)
    warned = rebound_error_bound("hertz_mindlin", 1.0 / 20.0, e)
    assert 0.5 * warned < worst <= warned


def test_mixed_restitution_and_pair_override():
    """Glass e = 0.5 with steel e = 0.9: the pair rebounds with the harmonic mean 0.6429
    (sphere-sphere and on the steel wall); an override (0.4) replaces it for both.
    dt = t_c/1000: measured 4e-5 (mixed) and 2e-4 (override) off; bound 2e-3 as above."""
    mixed = harmonic_mean(0.5, 0.9)
    cases = [("pair", 1.0, 0.3), ("wall", 1.0, 0.3)]
    for model, e in ((make_model(0.5, 0.9), mixed),
                     (make_model(0.5, 0.9, pairs={("glass", "steel"): {"restitution": 0.4}}), 0.4)):
        for measured, _, _ in impacts(model, cases, fine_step()):
            assert measured == pytest.approx(e, rel=2e-3)


def test_duration_constant_by_quadrature():
    """The reference's own constant against the Beta-function closed form
    C = 2 (5/4)^(2/5) (2/5) B(2/5, 1/2) = 3.21807 (to 1e-12)."""
    from tests.support.contact_cases import hertz_duration_constant
    closed = 2.0 * 1.25 ** 0.4 * 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)
    assert hertz_duration_constant() == pytest.approx(closed, rel=1e-12)
    assert closed == pytest.approx(3.2181, abs=1e-4)
