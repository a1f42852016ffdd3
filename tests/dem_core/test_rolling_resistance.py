"""Rolling resistance: the constant-torque law and EPSD (Ai et al. 2011, Powder Technol.
206:269, models A and C) against rigid-body mechanics.

A sphere (I = 2/5 m r^2) rolling without slip on a plane, resisted by the torque
M_r = mu_r r F_n: m a = m g sin(theta) + F, I a / r = -r F - M_r (F the friction at the
contact, along the slope), so a = (5/7) g (sin(theta) - mu_r cos(theta)); the friction
needed, |F| = m g ((2/7) sin(theta) + (5/7) mu_r cos(theta)), stays below mu F_n here. On
the flat (theta = 0) a sphere launched rolling at v0 decelerates at (5/7) mu_r g and stops
after s = v0^2 / (2 (5/7) mu_r g) = 7 v0^2 / (10 mu_r g). Below the rolling-friction angle
(tan(theta) < mu_r) the EPSD spring holds it: at rest, the friction carries the weight's
slope component m g sin(theta) (tangential spring F / k_t) and the rolling spring the torque
r m g sin(theta) (turned by that over k_r), so the centre moves by
m g sin(theta) (1/k_t + r^2/k_r), k_r = 2.25 k_n mu_r^2 r^2 (Ai et al. Eq. 16).
"""

import numpy as np
import pytest

from dem_core import ContactModel, Material, Simulation
from tests.support.contact_cases import effective_youngs, hertz_stiffness, sphere_mass

G = 9.81
R, RHO = 0.003, 2500.0
M = sphere_mass(R, RHO)
MU, MU_R = 0.5, 0.2
BALL = {"density": RHO, "youngs_modulus": 1.0e7, "poisson_ratio": 0.25, "restitution": 0.5,
        "friction": MU, "rolling_friction": MU_R}
#: K of F = K d^(3/2) for the sphere on a wall of its own material
K_WALL = hertz_stiffness(effective_youngs(1.0e7, 0.25, 1.0e7, 0.25), R)
KN = 1.0e4  # linear law


def hertz_sim(rolling, theta=0.0, **model_kw):
    model = ContactModel([Material("ball", **BALL)], law="hertz_mindlin", rolling=rolling,
                         **model_kw)
    g = G * np.array([np.sin(theta), 0.0, -np.cos(theta)])
    sim = Simulation(model, gravity=g)
    sim.add_plane((0, 0, 0), (0, 0, 1))
    overlap = (M * G * np.cos(theta) / K_WALL) ** (2.0 / 3.0)  # resting on the plane
    return sim, overlap


def linear_sim(rolling, theta=0.0, gravity=True, density=RHO, restitution=0.5, **model_kw):
    ball = Material("ball", density=density, stiffness=KN, restitution=restitution, friction=MU,
                    rolling_friction=MU_R)
    model = ContactModel([ball], law="linear", rolling=rolling, **model_kw)
    g = G * np.array([np.sin(theta), 0.0, -np.cos(theta)]) if gravity else np.zeros(3)
    sim = Simulation(model, gravity=g)
    sim.add_plane((0, 0, 0), (0, 0, 1))
    return sim


def sample(sim, duration, every=20):
    t, x, v, w = [], [], [], []

    def take(s):
        t.append(s.time)
        x.append(s.positions[0, 0])
        v.append(s.velocities[0, 0])
        w.append(s.angular_velocities[0, 1])

    sim.run(duration, take, every=every)
    return map(np.array, (t, x, v, w))


@pytest.mark.parametrize("rolling", ["constant", "epsd"])
def test_rolling_sphere_stops_after_7_v0_squared_over_10_mu_r_g(rolling):
    """v0 = 0.2 m/s, omega0 = v0/r, mu_r = 0.2, Hertz, the default step: s = 14.27 mm after
    0.143 s. While rolling the deceleration is (5/7) mu_r g and v = omega r: slope of
    v(t) between 0.2 and 0.8 of the stopping time, measured 4e-14 (constant) and 5e-14
    (epsd) off, no slip to 2e-15; bounds 1e-9.
    Constant law: it stops 2.0e-5 short of s (the friction spring's start-up and the
    last step) and rests (at 1.5 times the stopping time |v| = 1.5e-19 v0); bounds 1e-4
    and 1e-9 v0.
    EPSD, its viscous part off (eta_r = 0): the spring must first turn by
    theta_m = mu_r r F_n / k_r = d0 / (2.25 mu_r r) = 2.7e-3 rad (r theta_m = 8.2 um,
    5.8e-4 of s) before it resists fully, then at the stop the undamped spring rocks the
    sphere about s - r theta_m by about r theta_m: measured within 1.5 r theta_m of s
    over the last third; bound 3 r theta_m. (With the default eta_r = 0.3 it stops 2.0 %
    short: the viscous torque acts on the whole rolling speed until the spring mobilises,
    an impulse of about C_r theta_m, 1 % of the angular momentum.)"""
    sim, overlap = hertz_sim(rolling, rolling_damping=0.0)
    v0 = 0.2
    sim.add_particles([[0, 0, R - overlap]], R, velocities=[[v0, 0, 0]], material="ball")
    sim.angular_velocities[0] = (0.0, v0 / R, 0.0)  # rolling: contact point at rest
    sim.invalidate()
    a = 5.0 / 7.0 * MU_R * G
    t_stop = v0 / a
    t, x, v, w = sample(sim, 1.5 * t_stop)
    rolling_window = (t > 0.2 * t_stop) & (t < 0.8 * t_stop)
    assert np.polyfit(t[rolling_window], v[rolling_window], 1)[0] == pytest.approx(-a, rel=1e-9)
    assert np.allclose(v[rolling_window], w[rolling_window] * R, rtol=1e-9)  # no slip
    s = 7.0 * v0 ** 2 / (10.0 * MU_R * G)
    if rolling == "constant":
        assert x[-1] == pytest.approx(s, rel=1e-4)
        assert abs(v[-1]) < 1e-9 * v0
    else:
        theta_m = overlap / (2.25 * MU_R * R)  # mu_r r F_n / k_r, k_r = 2.25 (F_n/d) mu_r^2 r^2
        assert np.max(np.abs(x[t > 1.0 * t_stop] - s)) < 3.0 * R * theta_m


@pytest.mark.parametrize("rolling", ["constant", "epsd"])
def test_rolls_down_an_incline_steeper_than_the_rolling_friction_angle(rolling):
    """tan(theta) = 2 mu_r: a = (5/7) g (sin(theta) - mu_r cos(theta)) = 1.30 m/s^2, the
    slope of v(t) after 0.05 s (transients of the springs) to 0.3 s. Measured: constant
    2.2e-14, epsd 2.1e-14; bound 1e-9 (Verlet integrates a constant acceleration exactly).
    Rolling: v = omega r, measured 1e-16; bound 1e-9."""
    theta = np.arctan(2.0 * MU_R)
    sim, overlap = hertz_sim(rolling, theta)
    sim.add_particles([[0, 0, R - overlap]], R, material="ball")
    t, x, v, w = sample(sim, 0.3)
    late = t > 0.05
    a = 5.0 / 7.0 * G * (np.sin(theta) - MU_R * np.cos(theta))
    assert np.polyfit(t[late], v[late], 1)[0] == pytest.approx(a, rel=1e-9)
    assert w[-1] * R == pytest.approx(v[-1], rel=1e-9)


def test_epsd_holds_a_sphere_below_the_rolling_friction_angle():
    """tan(theta) = 0.4 mu_r, linear law (k_n = k_t = 1e4 N/m): after 0.3 s the sphere rests
    displaced by m g sin(theta) (1/k_t + r^2/k_r) = m g sin(theta) / k_n (1 + 1/(2.25 mu_r^2))
    (12.1 times the tangential spring's share; the start-up overshoot stays below the
    cap: measured at most 1.39 times the final displacement). Measured: 3e-15 off,
    speed 9e-19 m/s; bounds 1e-9 and 1e-12 m/s (the springs' oscillations decay in ms)."""
    theta = np.arctan(0.4 * MU_R)
    sim = linear_sim("epsd", theta)
    overlap = M * G * np.cos(theta) / KN
    sim.add_particles([[0, 0, R - overlap]], R, material="ball")
    t, x, v, w = sample(sim, 0.3)
    held = M * G * np.sin(theta) / KN * (1.0 + 1.0 / (2.25 * MU_R ** 2))
    assert x[-1] == pytest.approx(held, rel=1e-9)
    assert np.max(np.abs(x)) < 2.0 * held  # bounded all along
    assert abs(v[-1]) < 1e-12


def test_constant_law_below_the_rolling_friction_angle_creeps_at_the_caps_speed():
    """The same incline with the constant law. Below its limit the torque is the one-step
    cap I |w_r| / dt (I = 2/5 m r^2, the inertia about the centre): a rotational dashpot
    of coefficient I / dt, so holding the torque the friction exerts, r m g sin(theta),
    takes w = r m g sin(theta) dt / I, and the sphere creeps downhill at
    v = w r = (5/2) g sin(theta) dt, a first-order artefact that vanishes with dt (3.2e-5
    m/s at the default dt, against the 0.17 m/s it would reach rolling freely in 0.3 s).
    The mean speed between 0.2 and 0.5 s at the default dt and at dt/2: measured 9e-13
    and 3.6e-12 off, the speed at the end 1e-14 (a steady creep); bound 1e-9."""
    theta = np.arctan(0.4 * MU_R)
    for fraction in (1.0, 0.5):
        sim = linear_sim("constant", theta)
        overlap = M * G * np.cos(theta) / KN
        sim.add_particles([[0, 0, R - overlap]], R, material="ball")
        sim.step(0)  # sets the default dt
        sim.dt = fraction * sim.dt
        sim.run(0.2)
        t, x, v, w = sample(sim, 0.3, every=200)
        creep = 2.5 * G * np.sin(theta) * sim.dt
        assert (x[-1] - x[0]) / (t[-1] - t[0]) == pytest.approx(creep, rel=1e-9)
        assert v[-1] == pytest.approx(creep, rel=1e-9)


# -- the laws' torques at a held contact ----------------------------------------------

HEAVY = 1.0e10  # kg/m^3 (1.1 t): a step's kick changes the imposed rotation by 1e-8 of it
OVERLAP = 1.0e-5
DT = 1.0e-5


def held_rolling_contact(rolling, **model_kw):
    """A sphere of the linear law pressed into the plane by OVERLAP, gravity off; e = 1, so
    that no normal damping acts on the residual normal speed of a step's kick."""
    sim = linear_sim(rolling, gravity=False, density=HEAVY, restitution=1.0, **model_kw)
    sim.dt = DT
    sim.add_particles([[0, 0, R - OVERLAP]], R, material="ball")
    sim.step(0)
    return sim


def impose_rolling(sim, omega):
    """Pure rolling about y at omega: the contact point does not slide."""
    sim.velocities[0] = (omega * R, 0.0, 0.0)
    sim.angular_velocities[0] = (0.0, omega, 0.0)


def rolling_torque(sim):
    """The rolling torque on the sphere: its torque less the friction's, -r n x F_t
    (the kicks let the contact point creep by 1e-13 m; k_t = 1e4 N/m turns that into a
    friction torque of 1e-7 of the rolling one)."""
    f = sim.forces[0]
    return sim.torques[0] + R * np.cross([0.0, 0.0, 1.0], [f[0], f[1], 0.0])


def torque_at_rest(sim):
    """The rolling torque with all motion stopped (EPSD: the spring alone, no damping)."""
    sim.velocities[0] = 0.0
    sim.angular_velocities[0] = 0.0
    sim.invalidate()
    sim.step(0)
    return rolling_torque(sim), sim.forces[0].copy()


@pytest.mark.parametrize("eta_r", [0.0, 0.3])
def test_epsd_spring_then_cap(eta_r):
    """Imposed rolling of theta_m/200 per step for 400 steps (theta_m = mu_r r F_n / k_r =
    0.0148 rad): the spring torque at rest is -k_r theta, k_r = 2.25 k_n mu_r^2 r^2, until
    it reaches mu_r r F_n, then stays there. While rolling below the cap the torque adds
    the damping -C_r omega, C_r = eta_r 2 sqrt(I_r k_r), I_r = 7/5 m r^2 (about the contact
    point); at the cap there is none. Measured: spring 1.0e-8 off (the kicks), with the
    damping (400 times the cap at this inertia) 2.0e-8, at the cap exact; bounds 1e-7
    and 1e-9."""
    sim = held_rolling_contact("epsd", rolling_damping=eta_r)
    m = sphere_mass(R, HEAVY)
    k_r = 2.25 * KN * MU_R ** 2 * R ** 2
    f_n = KN * OVERLAP
    cap = MU_R * R * f_n
    omega = cap / k_r / 200.0 / DT
    c_r = eta_r * 2.0 * np.sqrt(1.4 * m * R * R * k_r)
    theta, below, capped = 0.0, 0, 0
    for _ in range(400):
        impose_rolling(sim, omega)
        sim.step(1)
        theta += omega * DT
        torque, f_n = rolling_torque(sim)[1], sim.forces[0, 2]
        spring, force = torque_at_rest(sim)
        if k_r * theta < cap * (1 - 1e-6):
            below += 1
            assert spring[1] == pytest.approx(-k_r * theta, rel=1e-7)
            assert torque == pytest.approx(-k_r * theta - c_r * omega, rel=1e-7)
        elif k_r * theta > cap * (1 + 1e-6):
            capped += 1
            assert torque == pytest.approx(-MU_R * R * f_n, rel=1e-9)
            assert spring[1] == pytest.approx(torque, rel=1e-9)
        assert abs(spring[0]) + abs(spring[2]) < 1e-12 * cap
    assert below > 150 and capped > 150


def test_constant_torque_and_its_one_step_cap():
    """Constant law, sphere on the plane: rolling at omega the torque is -mu_r r F_n
    whenever I omega / dt exceeds that (I = 2/5 m r^2, about the centre), else
    -I omega / dt (it stops the spin within a step). Evaluated at the held state (no time
    passes): measured 2e-16; bound 1e-12."""
    sim = held_rolling_contact("constant")
    m = sphere_mass(R, HEAVY)
    inertia = 0.4 * m * R * R
    limit = MU_R * R * KN * OVERLAP
    threshold = limit * DT / inertia
    for omega in (0.1 * threshold, 0.5 * threshold, 2.0 * threshold, 100.0 * threshold):
        impose_rolling(sim, omega)
        sim.invalidate()
        sim.step(0)
        f_n = sim.forces[0, 2]
        expected = min(MU_R * R * f_n, inertia * omega / DT)
        assert sim.torques[0, 1] == pytest.approx(-expected, rel=1e-12)


def test_constant_torque_between_two_spheres():
    """Pair, spheres of 3 and 2 mm pressed along x, spun so that their contact points do
    not slide (r_1 w_1 + r_2 w_2 = 0 across the normal) with different twists about the
    line of centres (which must not count): w_r = w_1 (1 + r_1/r_2) across it. Torque
    -mu_r R* F_n w_r/|w_r| on the first and the opposite on the second, or below the
    one-step cap -I w_r/dt with I = 1/(1/I_1 + 1/I_2), I = 2/5 m r^2.
    Evaluated at the held state: measured exact (F_n 4e-14 from the positions); bound
    1e-12."""
    ball = Material("ball", density=HEAVY, stiffness=KN, restitution=0.5, friction=MU,
                    rolling_friction=MU_R)
    sim = Simulation(ContactModel([ball], law="linear", rolling="constant"),
                     gravity=(0, 0, 0), dt=DT)
    r1, r2 = R, 0.002
    sim.add_particles([[0, 0, 0], [r1 + r2 - OVERLAP, 0, 0]], [r1, r2], material="ball")
    sim.step(0)
    m1, m2 = sphere_mass(r1, HEAVY), sphere_mass(r2, HEAVY)
    inertia = 1.0 / (1.0 / (0.4 * m1 * r1 ** 2) + 1.0 / (0.4 * m2 * r2 ** 2))
    r_eff = r1 * r2 / (r1 + r2)
    limit = MU_R * r_eff * KN * OVERLAP
    for w_rel in (0.2 * limit * DT / inertia, 50.0 * limit * DT / inertia):
        w1 = w_rel / (1.0 + r1 / r2)
        sim.angular_velocities[0] = (5.0, w1, 0.0)
        sim.angular_velocities[1] = (-3.0, -r1 / r2 * w1, 0.0)
        sim.invalidate()
        sim.step(0)
        f_n = sim.forces[1, 0]  # pushes the second sphere along +x
        assert f_n == pytest.approx(KN * OVERLAP, rel=1e-12)
        expected = min(MU_R * r_eff * f_n, inertia * w_rel / DT)
        tiny = 1e-15 * expected
        assert sim.torques[0] == pytest.approx([0.0, -expected, 0.0], rel=1e-12, abs=tiny)
        assert sim.torques[1] == pytest.approx([0.0, expected, 0.0], rel=1e-12, abs=tiny)


def test_a_rolling_law_needs_friction():
    ball = Material("ball", density=RHO, stiffness=KN, restitution=0.5, friction=0.0,
                    rolling_friction=MU_R)
    with pytest.raises(ValueError, match="friction"):
        Simulation(ContactModel([ball], law="linear", rolling="epsd"))


def test_a_rolling_law_needs_rotation():
    ball = Material("ball", density=RHO, stiffness=KN, restitution=0.5, friction=MU,
                    rolling_friction=MU_R)
    with pytest.raises(ValueError, match="rotation"):
        Simulation(ContactModel([ball], law="linear", rolling="constant"), rotation=False)
