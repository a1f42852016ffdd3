"""Two-way falling particle (demos/falling_particle.py): a 2 mm particle held at its
terminal velocity by an upflow U = v_t in a real gas box, coupled both ways.

References: (1) the particle's slip against the gas interpolated at it settles at
the terminal velocity with buoyancy, v_t,b (Eq. 30 with g (1 - rho_g / rho_p)):
within 5e-4 relative (what is left: its own eps < 1 in the Di Felice law, ~1e-4,
and the unfinished relaxation, e^-3 of the initial 1e-3; measured -2.2e-4 and
-2.6e-4); (2) the gas it decelerates (the deficit U - u(x_p)) is positive and grows
as the cells shrink against the particle (h = 10 d vs 6 d; measured 3.9 and 8.7 mm/s,
a factor 2.3 where a deficit ~ F / (rho_g U h^2) predicts (10/6)^2 = 2.8; checked
above 1.5): the self-interaction of unresolved coupling, which moves the far-field
terminal velocity U - v_p = v_t,b + deficit (measured: -0.02 % and +0.06 % against
Eq. 30's v_t, buoyancy -0.08 % included). With the gas force held
over each gas step the steady state is the same (a held force equals the
re-evaluated one once the particle no longer accelerates): reference (1) again.
"""

import pytest


@pytest.mark.slow  # the demo's --quick run (tests/demos) checks the coarsest box every make test
def test_two_way_terminal_velocity_moves_by_the_gas_deficit(falling_demo):
    coarse, fine = falling_demo.two_way(3), falling_demo.two_way(5)
    for r in (coarse, fine):
        print(f"\nh = {r['cell_over_d']:.0f} d: deficit {r['deficit']:.5f} m/s, local slip "
              f"{r['slip_local']:.5f} (v_t,b {r['v_terminal_buoyant']:.5f}), shift "
              f"{100 * r['shift']:+.3f} %")
        assert r["slip_local"] == pytest.approx(r["v_terminal_buoyant"], rel=5e-4)
        assert r["deficit"] > 0
    assert fine["deficit"] > 1.5 * coarse["deficit"]


def test_held_gas_forces_reach_the_same_terminal_velocity(falling_demo):
    r = falling_demo.two_way(3, hold_forces=True)
    assert r["slip_local"] == pytest.approx(r["v_terminal_buoyant"], rel=5e-4)
