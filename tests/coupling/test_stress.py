"""Stress cases of the coupling: strongly coupled fine particles and a dense bed.

References: (1) fine particles whose drag response time is below the scene's gas
step: a coarse grain of d_f = 50 um in 3 mm particles (s = 60; tau_p = 0.76 ms at
lift-off against the 2 ms gas step) at 3x its Ergun/Eq. 34 lift-off velocity. At
2 ms the coupling is unstable (it blew up within 8 steps: coupling.policy explains
why), so the run caps the gas step at tau_p / 2 and re-evaluates the drag at every
DEM step (hold_forces "auto": held forces, explicit over the gas step, went unstable
here at tau_p / 2); it must then stay bounded and its fluidised bed's time-mean
pressure drop carry its weight: the plateau within 5 % of W / (A H) (measured +3.3 %
over 0.1 s; the bed does not reach the lid).
(2) A dense frozen bed at gas fraction 0.30 filling the column (an FCC lattice
commensurate with the 10 mm cells, so every node but the box's 8 corners sees
eps = 0.30): the gas marches to a steady state whose gradient is the uniform-bed
value of the drag law, -dp/dy = n F_d(eps, U/eps) / eps (model A, n the number
density; Di Felice at eps = 0.3), to 1e-4 (the uniform solution lies in the discrete
space; the corners' eps, 0.30 +- 0.011, move the fit by 5e-5: measured 4.9e-5), and
the particles carry the pressure drop less the gas's weight to 1e-5 (the drag
balances to round-off; the particles' -V grad p(x_p) matches the gas's integral of
(1 - eps) grad p up to the deposit's quadrature: measured 1.2e-6). The march is
steady to round-off (measured 3e-16 between the last five steps; bound 1e-6), and
eps = 0.30 to round-off away from the corners (measured 1e-14; bound 1e-9).
Where such a bed ends inside the column (the gas fraction jumps 0.3 -> 1 within a
cell or two), mass conservation through every layer is tests/coupling/
test_bed_top_mass_flux.py's.
"""

import warnings

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest
import ufl
from dolfinx import fem

from coupling import CouplingWarning, GasParticleExchange
from dem_core import Simulation
from dem_core.simulation import fine_drag
from fem_gas import GasProperties, GasSolver, Inlet, box_mesh
from gasgrain.correlations import ergun_liftoff_velocity
from gasgrain.cases import cases_of
from gasgrain.fluidised_bed import gas_step_and_hold, run_inflow, settled_bed
from gasgrain.scene import load
from tests.support.demos import SCENE

ETA, RHO = 1.8e-5, 1.2


@pytest.mark.slow
def test_fine_coarse_grain_below_the_gas_step_stays_stable(tmp_path):
    u_lift = ergun_liftoff_velocity(0.42, 5e-5, 1000.0, RHO, ETA)
    scene = load(SCENE, ["vessel.size=[0.03,0.09,0.03]", "vessel.cells=[3,9,3]",
                         "cases.resolved=[]", "cases.coarse_grain=[[5e-5,0.003]]",
                         "cases.duration=0.2", "cases.sample_after=0.1",
                         "output.snapshot=false"])
    (case,) = cases_of(scene)
    bed = settled_bed(scene, case, tmp_path)
    dt, held = gas_step_and_hold(scene, case, bed)
    assert dt < 0.5 * scene.gas.gas_dt  # tau_p < gas_dt: capped
    assert not held  # "auto": re-evaluated at tau_p / 2
    with warnings.catch_warnings():
        warnings.simplefilter("error", CouplingWarning)  # the capped step stays below tau_p
        r = run_inflow(scene, case, bed, 3.0 * u_lift, None)
    weight = bed["packing"]["n"] * 1000.0 * np.pi / 6 * 0.003 ** 3 * 9.81
    per_height = weight / (0.03 * 0.03 * bed["packing"]["height"])
    print(f"\nU = {3 * u_lift:.4f} m/s: plateau {r.mean:.0f} +- {r.std:.0f} Pa/m, weight "
          f"{per_height:.0f} Pa/m, expansion {np.mean(r.expansion):+.3f}")
    assert np.all(np.isfinite(r.gradients))
    assert r.mean == pytest.approx(per_height, rel=0.05)
    assert 0.0 < np.mean(r.expansion) < 0.5  # fluidised, below the lid


def fcc_lattice(size, a, ymax):
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) + 0.25
    n = [round(size[0] / a), round(ymax / a), round(size[2] / a)]
    cells = np.array([[i, j, k] for i in range(n[0]) for j in range(n[1]) for k in range(n[2])])
    return ((cells[:, None, :] + basis[None]) * a).reshape(-1, 3)


def test_dense_frozen_bed_at_gas_fraction_0_3():
    size, a, u_in = (0.04, 0.06, 0.04), 0.005, 0.3
    d = a * (0.7 * 6 / (4 * np.pi)) ** (1 / 3)  # FCC of solid fraction 0.70
    x = fcc_lattice(size, a, size[1])
    sim = Simulation(overlap_limit=0.0)
    sim.add_particles(x, 0.5 * d, 1000.0)
    sim.enable_gas("di_felice", density=RHO, viscosity=ETA)
    gas = GasSolver(box_mesh(size=size, cells=(4, 6, 4)), GasProperties(RHO, ETA),
                    {"inlet": Inlet((0, u_in, 0)), "outlet": "outlet", "walls": "slip"})
    ex = GasParticleExchange(sim, gas)
    coords = gas.Q.tabulate_dof_coordinates()
    y = coords[:, 1]
    corner = np.all(np.isclose(coords, 0) | np.isclose(coords, size), axis=1)
    inner = ~np.any(np.isclose(coords[:, [0, 2]], 0) | np.isclose(coords[:, [0, 2]], 0.04), axis=1)
    slopes = []
    for _ in range(30):
        ex.to_gas()
        gas.step(5e-3)
        ex.to_particles()
        slopes.append(-np.polyfit(y[inner], gas.p.x.array[inner], 1)[0] - RHO * 9.81)
    # every node but the box's 8 corners (where the FCC basis is not symmetric: 0.30 +-
    # 0.011) sees eps = 0.30
    assert gas.eps.x.array[~corner] == pytest.approx(0.30, abs=1e-9)
    assert abs(slopes[-1] - slopes[-5]) < 1e-6 * slopes[-1]  # steady, bounded
    gm = gas.gas_mesh
    ds = ufl.Measure("ds", domain=gm.mesh, subdomain_data=gm.facet_tags)
    drop = fem.assemble_scalar(fem.form(gas.p * ds(gm.tag("inlet")) - gas.p * ds(gm.tag("outlet"))))
    gas_weight = RHO * 9.81 * fem.assemble_scalar(fem.form(gas.eps * ufl.dx))
    assert sim.gas_force[:, 1].sum() == pytest.approx(drop - gas_weight, rel=1e-5)
    n = 4 / a ** 3
    f_d = np.linalg.norm(fine_drag("di_felice", (0, u_in / 0.3, 0), 0.3, d, RHO, ETA))
    expected = n * f_d / 0.3
    print(f"\neps 0.30: -dp/dy = {slopes[-1]:.0f} Pa/m, uniform-bed drag law {expected:.0f}")
    assert slopes[-1] == pytest.approx(expected, rel=1e-4)
