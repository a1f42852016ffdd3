"""Two-way falling particle (demos/falling_particle.py): a 2 mm particle held at its
terminal velocity by an upflow U = v_t in a real gas box, coupled both ways.

References: (1) the particle's slip against the gas interpolated at it settles at
the terminal velocity of the gas it sees, computed in the demo independently of the
core: Di Felice's drag at the particle's own gas fraction eps_p (its volume deposited
into the P1 field: 1 - 1.1e-4 in the 10 d box, 1 - 5.1e-4 in the 6 d box) against the
weight less the pressure-gradient force of the local gradient (5-8 % above the
hydrostatic: it carries the drag deposited into the gas). Within 1e-4 relative: what
is left is the relaxation still under way at 1.2 s (e^-3 of the initial offset of
~1e-3, 5e-5); measured +0.7e-5 and -2.7e-5. Against the terminal velocity at eps = 1
with buoyancy alone, v_t,b, the slip lies 1.4e-4 and 5.5e-4 below: Di Felice's
voidage factor eps^(2 - chi) raises the drag by ~1.5 (1 - eps_p), so the finer box
reads further off. (2) The gas it decelerates (the deficit U - u(x_p)) is positive and
grows as the cells shrink against the particle (h = 10 d vs 6 d; measured 3.1 and 8.5
mm/s, a factor 2.7 where a deficit ~ F / (rho_g U h^2) predicts (10/6)^2 = 2.8;
checked above 1.5): the self-interaction of unresolved coupling, which moves the
far-field terminal velocity U - v_p = v_t,b + deficit. With the gas force held over
each gas step the steady state is the same (a held force equals the re-evaluated one
once the particle no longer accelerates): reference (1) again.
"""

import pytest


@pytest.mark.slow  # the demo's --quick run (tests/demos) checks the coarsest box every make test
def test_two_way_terminal_velocity_moves_by_the_gas_deficit(falling_demo):
    coarse, fine = falling_demo.two_way(3), falling_demo.two_way(5)
    for r in (coarse, fine):
        print(f"\nh = {r['cell_over_d']:.0f} d: deficit {r['deficit']:.5f} m/s, local slip "
              f"{r['slip_local']:.6f} (at eps_p {r['eps_at_particle']:.6f}: "
              f"{r['v_terminal_local']:.6f}; v_t,b {r['v_terminal_buoyant']:.6f}), shift "
              f"{100 * r['shift']:+.3f} %")
        assert r["slip_local"] == pytest.approx(r["v_terminal_local"], rel=1e-4)
        assert r["deficit"] > 0
    assert fine["deficit"] > 1.5 * coarse["deficit"]


def test_held_gas_forces_reach_the_same_terminal_velocity(falling_demo):
    r = falling_demo.two_way(3, hold_forces=True)
    assert r["slip_local"] == pytest.approx(r["v_terminal_local"], rel=1e-4)
