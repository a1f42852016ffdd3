"""Gas through a packed bed of fixed particles: the settled 6 mm bed of the paper's
box, frozen, with gas entering at 0.2-0.6 m/s (superficial) through the base.

References: (1) Ergun's equation, Eq. 33 written with the void fraction, for the
bed's mean deposited void fraction in the region where the gradient is measured
(interior, 3-17 cm), after marching 0.15 s to a steady state: within 10 %, as our
drag is Di Felice's, not Ergun's, on a bed resolved by 10.2 mm cells (measured:
+4.3, +5.5, +5.7 % at 0.2, 0.4, 0.6 m/s; -1.4 % with Taylor-Hood). (2) Momentum
balance with free-slip walls (no wall shear): the pressure drop over the box minus
the weight of the gas in it, (p_in - p_out) A - rho_g g int(eps) dx, equals the
total gas force on the particles (drag plus pressure-gradient force), within 1 %
(measured: 0.01-0.13 % equal order, 0.61 % Taylor-Hood). Both for the equal-order
gas on the paper's 10.2 mm cells and for Taylor-Hood (Q2/Q1, the exchange's fields
in Q1) on 20.4 mm cells (5 x 15 x 5: 12k unknowns, about the equal-order grid's
15k; the slow tier). Equal order with the scenes' block-ILU GMRES, Taylor-Hood with
LU. The march must have reached its steady state: the gradient moves by less than
1e-3 over its last five steps (a hundredth of the Ergun band).
"""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest
import ufl
from dolfinx import fem
from mpi4py import MPI

from coupling import GasParticleExchange
from fem_gas import GasProperties, GasSolver, Inlet, box_mesh
from fem_gas.solver_options import ILU

ETA, RHO, D = 1.8e-5, 1.2, 0.006
LO, HI = 0.03, 0.17  # where the gradient is measured [m]


@pytest.fixture(scope="module")
def frozen_bed(settled_6mm_bed):
    sim, _ = settled_6mm_bed
    sim.velocities[:] = 0.0
    sim.angular_velocities[:] = 0.0
    sim.enable_gas("di_felice", density=RHO, viscosity=ETA)
    return sim


def ergun(void, u):
    return (150 * ETA * (1 - void) ** 2 * u / (void ** 3 * D ** 2)
            + 1.75 * RHO * (1 - void) * u ** 2 / (void ** 3 * D))


@pytest.mark.parametrize("u_in, discretisation, cells", [
    pytest.param(0.2, "equal-order", 10, marks=pytest.mark.slow), (0.4, "equal-order", 10),
    pytest.param(0.6, "equal-order", 10, marks=pytest.mark.slow),
    pytest.param(0.4, "taylor-hood", 5, marks=pytest.mark.slow)])
def test_pressure_gradient_and_momentum_balance(frozen_bed, u_in, discretisation, cells):
    sim = frozen_bed
    gm = box_mesh(cells=(cells, 3 * cells, cells))
    gas = GasSolver(gm, GasProperties(RHO, ETA), {"inlet": Inlet((0, u_in, 0)),
                                                  "outlet": "outlet", "walls": "slip"},
                    discretisation=discretisation, field_degree=1,
                    petsc_options=ILU if discretisation == "equal-order" else None)
    ex = GasParticleExchange(sim, gas)
    y = gas.Q.tabulate_dof_coordinates()[:, 1]
    inside = (y > LO) & (y < HI)
    slopes = []
    for _ in range(30):  # march to steady state, the drag coefficients updated each step
        ex.to_gas()
        gas.step(5e-3)
        ex.to_particles()
        slopes.append(-np.polyfit(y[inside], gas.p.x.array[inside], 1)[0] - RHO * 9.81)
    slope = slopes[-1]
    assert abs(slopes[-1] - slopes[-5]) < 1e-3 * slope  # steady
    x = ufl.SpatialCoordinate(gm.mesh)
    band = ufl.conditional(ufl.And(ufl.gt(x[1], LO), ufl.lt(x[1], HI)), 1.0, 0.0)
    total = lambda f: gm.mesh.comm.allreduce(fem.assemble_scalar(fem.form(f)), op=MPI.SUM)  # noqa: E731
    void = total(gas.eps * band * ufl.dx) / total(band * ufl.dx)
    print(f"\nU = {u_in}: -dp/dy = {slope:.1f} Pa/m, Ergun({void:.3f}) = {ergun(void, u_in):.1f}")
    assert slope == pytest.approx(ergun(void, u_in), rel=0.10)

    ds = ufl.Measure("ds", domain=gm.mesh, subdomain_data=gm.facet_tags)
    area = 0.102 * 0.102
    p_in = total(gas.p * ds(gm.tag("inlet"))) / area
    p_out = total(gas.p * ds(gm.tag("outlet"))) / area
    net = (p_in - p_out) * area - RHO * 9.81 * total(gas.eps * ufl.dx)
    on_particles = sim.gas_force[:, 1].sum()
    print(f"   (p_in - p_out) A - gas weight = {net:.5f} N, on particles = {on_particles:.5f} N")
    assert on_particles == pytest.approx(net, rel=0.01)
