"""Materials and their mixing in a contact model, and two materials in one simulation.

Reference mixing (Johnson 1985, Contact Mechanics, Eq. 4.22; Mindlin 1949; Di Renzo & Di
Maio 2004, Chem. Eng. Sci. 59:525): E* = 1/((1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2),
G* = 1/((2 - nu_1)/G_1 + (2 - nu_2)/G_2), G = E/(2 (1 + nu)); restitution, friction, rolling
friction and the linear springs take the harmonic mean 2ab/(a+b) (0 if either is 0) unless
the pair overrides them. A frictionless material therefore makes every contact it is in
frictionless: such particles never carry a tangential force nor spin. On an incline at
theta a frictionless sphere slides at g sin(theta), a frictional one rolls at
(5/7) g sin(theta) (tan(theta) < 7/2 mu).
"""

import numpy as np
import pytest

from dem_core import ContactModel, Material, Simulation
from tests.support.contact_cases import (effective_shear, effective_youngs, harmonic_mean,
                                         hertz_stiffness, sphere_mass)

GLASS = {"density": 2500.0, "youngs_modulus": 6.3e10, "poisson_ratio": 0.22,
         "restitution": 0.9, "friction": 0.3, "rolling_friction": 0.1}
STEEL = {"density": 7800.0, "youngs_modulus": 2.0e11, "poisson_ratio": 0.29,
         "restitution": 0.6, "friction": 0.5, "rolling_friction": 0.05}


def hertz_model(**kw):
    return ContactModel([Material("glass", **GLASS), Material("steel", **STEEL)],
                        law="hertz_mindlin", **kw)


@pytest.mark.parametrize("a, b", [("glass", "steel"), ("steel", "glass"), ("glass", "glass"),
                                  ("steel", "steel")])
def test_hertz_pair_coefficients(a, b):
    """model.pair against the mixing rules evaluated here (bound 1e-12: round-off)."""
    ma, mb = (GLASS if a == "glass" else STEEL), (GLASS if b == "glass" else STEEL)
    pair = hertz_model().pair(a, b)
    moduli = (ma["youngs_modulus"], ma["poisson_ratio"], mb["youngs_modulus"], mb["poisson_ratio"])
    assert pair["effective_youngs_modulus"] == pytest.approx(effective_youngs(*moduli), rel=1e-12)
    assert pair["effective_shear_modulus"] == pytest.approx(effective_shear(*moduli), rel=1e-12)
    for key in ("restitution", "friction", "rolling_friction"):
        assert pair[key] == pytest.approx(harmonic_mean(ma[key], mb[key]), rel=1e-12)


def test_hand_computed_glass_steel_values():
    """The glass-steel pair by hand: E* = 1/(0.9516/6.3e10 + 0.9159/2e11) = 5.0802e10 Pa,
    G* = 1/(1.78/2.5820e10 + 1.71/7.7519e10) = 1.0989e10 Pa, e = 2(0.9)(0.6)/1.5 = 0.72,
    mu = 0.375, mu_r = 0.0667 (to the digits written, 1e-4)."""
    pair = hertz_model().pair("glass", "steel")
    assert pair["effective_youngs_modulus"] == pytest.approx(5.0802e10, rel=1e-4)
    assert pair["effective_shear_modulus"] == pytest.approx(1.0989e10, rel=1e-4)
    assert pair["restitution"] == pytest.approx(0.72, rel=1e-12)
    assert pair["friction"] == pytest.approx(0.375, rel=1e-12)
    assert pair["rolling_friction"] == pytest.approx(0.2 / 3.0, rel=1e-12)


def test_pair_override_replaces_only_what_it_names():
    model = hertz_model(pairs={("glass", "steel"): {"restitution": 0.4, "friction": 0.8}})
    for a, b in (("glass", "steel"), ("steel", "glass")):
        pair = model.pair(a, b)
        assert pair["restitution"] == 0.4
        assert pair["friction"] == 0.8
        assert pair["rolling_friction"] == pytest.approx(harmonic_mean(0.1, 0.05), rel=1e-12)
    assert model.pair("glass", "glass")["restitution"] == pytest.approx(0.9, rel=1e-12)
    assert model.pair("steel", "steel")["friction"] == pytest.approx(0.5, rel=1e-12)


def test_linear_pair_springs():
    """Linear law: k_n and k_t mix harmonically; k_t defaults to the material's k_n."""
    a = Material("a", density=1000.0, stiffness=1.0e4, tangential_stiffness=5.0e3,
                 restitution=0.5, friction=0.1)
    b = Material("b", density=1000.0, stiffness=3.0e4, restitution=0.7, friction=0.2)
    model = ContactModel([a, b], pairs={("a", "a"): {"stiffness": 2.0e4}})
    ab = model.pair("a", "b")
    assert ab["stiffness"] == pytest.approx(harmonic_mean(1.0e4, 3.0e4), rel=1e-12)
    assert ab["tangential_stiffness"] == pytest.approx(harmonic_mean(5.0e3, 3.0e4), rel=1e-12)
    assert ab["restitution"] == pytest.approx(harmonic_mean(0.5, 0.7), rel=1e-12)
    assert model.pair("b", "b")["tangential_stiffness"] == pytest.approx(3.0e4, rel=1e-12)
    assert model.pair("a", "a")["stiffness"] == 2.0e4


def test_unknown_material_names_are_named():
    with pytest.raises(ValueError, match="granite"):
        hertz_model(wall_material="granite")
    with pytest.raises(ValueError, match="granite"):
        hertz_model(pairs={("glass", "granite"): {"friction": 0.2}})
    sim = Simulation(hertz_model(), gravity=(0, 0, 0))
    with pytest.raises(ValueError, match="granite"):
        sim.add_particles([[0, 0, 0]], 0.001, material="granite")
    with pytest.raises(ValueError, match="granite"):
        sim.add_particles([[0, 0, 0], [0.01, 0, 0]], 0.001, material=["glass", "granite"])
    with pytest.raises(ValueError, match="granite"):
        sim.add_plane((0, 0, 0), (0, 0, 1), material="granite")


# -- two materials in one simulation ---------------------------------------------------

ROUGH = {"density": 2500.0, "youngs_modulus": 1.0e7, "poisson_ratio": 0.25,
         "restitution": 0.5, "friction": 0.5}
SMOOTH = {"density": 1500.0, "youngs_modulus": 2.0e7, "poisson_ratio": 0.3,
          "restitution": 0.5, "friction": 0.0}
R = 0.002


def two_material_sim(gravity):
    model = ContactModel([Material("rough", **ROUGH), Material("smooth", **SMOOTH)],
                         law="hertz_mindlin", wall_material="rough")
    return Simulation(model, gravity=gravity)


def test_binary_bed_frictionless_particles_carry_no_tangential_force():
    """200 spheres (2 mm), half rough (mu = 0.5), half smooth (mu = 0), dropped in a rough
    box and settled for 0.3 s. Every contact of a smooth sphere has mu = 0 by the harmonic
    mean: their torques and spins stay exactly 0 (a tangential force on any of their
    contacts would torque it) and they hold no spring, while rough ones spin (measured up
    to 150 rad/s) and store springs. Settled: the kinetic energy left is 9.3e-4 of the energy released (1.5e-2
    after 0.1 s); bound 2e-3."""
    sim = two_material_sim((0.0, 0.0, -9.81))
    sim.add_box((0, 0, 0), (0.025, 0.025, 0.08))
    rng = np.random.default_rng(7)
    g = np.arange(0.0035, 0.024, 0.0045)
    x = np.array([[a, b, c] for c in np.arange(0.004, 0.08, 0.0045)[:8] for a in g for b in g])
    x += rng.uniform(-2e-4, 2e-4, x.shape)  # 4.5 mm apart: no overlaps at the start
    names = np.array(["rough", "smooth"] * 100)
    rng.shuffle(names)
    sim.add_particles(x, R, velocities=rng.normal(0.0, 0.1, x.shape), material=list(names))
    start = sim.potential_energy() + sim.kinetic_energy()
    smooth = names == "smooth"
    assert np.array_equal(sim.materials, smooth.astype(int))
    assert np.allclose(sim.densities, np.where(smooth, SMOOTH["density"], ROUGH["density"]))
    spin = []

    def check(s):
        assert not np.any(s.angular_velocities[smooth])
        assert not np.any(s.torques[smooth])
        spin.append(np.abs(s.angular_velocities[~smooth]).max())

    sim.run(0.3, check, every=500)
    assert max(spin) > 1.0
    history = sim.contact_history()
    ids = sim.ids
    smooth_ids = set(ids[smooth].tolist())
    with_smooth = np.array([a in smooth_ids or b in smooth_ids for a, b in history.pair_ids])
    assert not with_smooth.any()  # frictionless pairs store no spring (nor its energy)
    assert (~with_smooth).any() and np.any(history.pair_springs)  # rough pairs hold springs
    assert sim.kinetic_energy() < 2e-3 * (start - sim.potential_energy())  # settled


def test_smooth_slides_and_rough_rolls_on_one_incline():
    """theta = 20 degrees, the plane of the rough material: the smooth sphere slides at
    g sin(theta) without spinning, the rough one rolls at (5/7) g sin(theta) (slopes of
    v(t) after 0.05 s; measured 7e-13 both, rolling v = w r to 1e-16; bound 1e-9: Verlet
    integrates a constant acceleration exactly once the spring transients have decayed)."""
    theta = np.radians(20.0)
    g = 9.81
    sim = two_material_sim(g * np.array([np.sin(theta), 0.0, -np.cos(theta)]))
    sim.add_plane((0, 0, 0), (0, 0, 1))
    start = []
    for name, props, y in (("rough", ROUGH, 0.0), ("smooth", SMOOTH, 0.01)):
        e_star = effective_youngs(props["youngs_modulus"], props["poisson_ratio"],
                                  ROUGH["youngs_modulus"], ROUGH["poisson_ratio"])
        m = sphere_mass(R, props["density"])
        overlap = (m * g * np.cos(theta) / hertz_stiffness(e_star, R)) ** (2.0 / 3.0)
        start.append([0.0, y, R - overlap])
        sim.add_particles([start[-1]], R, material=name)
    t, v, w = [], [], []

    def take(s):
        t.append(s.time)
        v.append(s.velocities[:, 0].copy())
        w.append(s.angular_velocities[:, 1].copy())

    sim.run(0.3, take, every=50)
    t, v, w = np.array(t), np.array(v), np.array(w)
    late = t > 0.05
    a_rough = np.polyfit(t[late], v[late, 0], 1)[0]
    a_smooth = np.polyfit(t[late], v[late, 1], 1)[0]
    assert a_rough == pytest.approx(5.0 / 7.0 * g * np.sin(theta), rel=1e-9)
    assert a_smooth == pytest.approx(g * np.sin(theta), rel=1e-9)
    assert w[-1, 0] * R == pytest.approx(v[-1, 0], rel=1e-9)
    assert not np.any(w[:, 1])
