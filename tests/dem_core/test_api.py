"""The Python facade: clear errors, time-step defaults, zero-copy views, and nothing
stored for physics a scene does not use.

Tolerances are round-off: the default dt is t_c/20 computed from the same numbers
(measured: equal to the last bit; 1e-14 allows another order of the product), and a
free sphere's flight, x + n dt v, is integrated exactly by velocity Verlet (measured
2.8e-16 relative; bound 1e-12)."""

import warnings

import numpy as np
import pytest

from tests.support.dem import DENSITY, MASS, RADIUS, make_sim
from dem_core import ContactLaw, Simulation, TimeStepWarning, TriangleSurface


@pytest.mark.parametrize("kw, field", [
    (dict(restitution=0.0), "restitution"), (dict(restitution=1.5), "restitution"),
    (dict(stiffness=-1.0), "stiffness"), (dict(friction=-0.1), "friction"),
    (dict(tangential_stiffness=0.0), "tangential_stiffness"),
])
def test_bad_contact_law_names_the_field(kw, field):
    with pytest.raises(ValueError, match=field):
        ContactLaw(**kw)


@pytest.mark.parametrize("kw, msg", [
    (dict(positions=[[0, 0]], radius=RADIUS, density=DENSITY), "shape"),
    (dict(positions=[[0, 0, 0]], radius=0.0, density=DENSITY), "radius"),
    (dict(positions=[[0, 0, 0]], radius=RADIUS, density=-1.0), "density"),
    (dict(positions=[[np.nan, 0, 0]], radius=RADIUS, density=DENSITY), "NaN"),
])
def test_bad_particles_are_refused(kw, msg):
    with pytest.raises(ValueError, match=msg):
        make_sim().add_particles(**kw)


def test_bad_box_and_surface():
    with pytest.raises(ValueError, match="lo < hi"):
        make_sim().add_box((0, 0, 0), (1, -1, 1))
    with pytest.raises(ValueError, match="shape"):
        TriangleSurface([[0, 0, 0]], [[0, 1]])
    with pytest.raises(FileNotFoundError, match="not found"):
        TriangleSurface.from_file("no/such/mesh.msh")


def test_default_dt_is_a_twentieth_of_contact_time():
    sim = make_sim()
    sim.add_particles([[0, 0, 0]], RADIUS, DENSITY)
    sim.step(1)
    tc = sim.contact.contact_time(0.5 * MASS)
    assert sim.dt == pytest.approx(tc / 20.0, rel=1e-14)


def test_large_dt_warns():
    sim = make_sim(dt=1e-3)
    sim.add_particles([[0, 0, 0]], RADIUS, DENSITY)
    with pytest.warns(TimeStepWarning, match="t_c/10"):
        sim.step(1)
    ok = make_sim(dt=0.05 * sim.contact_time())
    ok.add_particles([[0, 0, 0]], RADIUS, DENSITY)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ok.step(1)


@pytest.mark.parametrize("restitution, fraction, warns", [
    (0.5, 20, False), (0.5, 12, True), (0.1, 20, True), (0.1, 90, False)])
def test_a_step_too_coarse_for_the_rebound_warns(restitution, fraction, warns):
    """The worst rebound error is ~0.42 (dt/t_c)/e (benchmarks/contact_rebound.py):
    at e = 0.5, t_c/20 keeps it at 4.2 % and t_c/12 does not (7 %); e = 0.1 needs
    t_c/84 for 5 %, and the warning says so."""
    probe = make_sim(restitution=restitution)
    probe.add_particles([[0, 0, 0]], RADIUS, DENSITY)
    sim = make_sim(restitution=restitution, dt=probe.contact_time() / fraction)
    sim.add_particles([[0, 0, 0]], RADIUS, DENSITY)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim.step(1)
    messages = [str(w.message) for w in caught if issubclass(w.category, TimeStepWarning)]
    assert bool(messages) == warns, messages
    if warns and restitution == 0.1:
        assert "t_c/84" in messages[0]


def test_arrays_are_views_of_the_core():
    sim = make_sim()
    sim.add_particles([[0, 0, 0], [0.1, 0, 0]], RADIUS, DENSITY)
    x = sim.positions
    assert np.shares_memory(x, sim.positions)
    sim.velocities[1] = (1.0, 0, 0)
    sim.step(10)
    assert sim.positions[1, 0] == pytest.approx(0.1 + 10 * sim.dt, rel=1e-12)
    assert x[1, 0] == sim.positions[1, 0]  # the view follows the state


def test_friction_off_stores_no_history():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 0.02, (50, 3))
    for mu, stored in ((0.0, False), (0.3, True)):
        sim = make_sim(friction=mu, overlap_limit=0.0)  # random centres overlap
        sim.add_box((-0.01, -0.01, -0.01), (0.03, 0.03, 0.03))
        sim.add_particles(x, RADIUS, DENSITY)
        sim.step(5)
        assert (sim.history_size > 0) == stored
        if not stored:
            assert not sim.angular_velocities.any()


def test_gravity_must_be_a_vector():
    with pytest.raises(ValueError, match="gravity"):
        Simulation(gravity=(0, -9.81))
