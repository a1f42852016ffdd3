"""The falling particle of the paper (Eq. 29-32): resolved vs coarse grain vs the ODE,
then the same particle in a real, two-way coupled gas.

Run:  python demos/falling_particle.py [-o results/falling_particle]

# One-way (the paper's derivation)
A sphere of diameter d_f and density rho falls from rest through quiescent gas
(eps = 1) under gravity and drag (Eq. 30, y up, v = v_y < 0):

    dv/dt = -g + (3/4) C_d(Re) rho_g v^2 / (rho d_f),
    C_d = (0.63 + 4.8 / sqrt(Re))^2,  Re = rho_g |v| d_f / eta     (Di Felice at eps = 1).

A coarse particle of d_c = s d_f whose drag is C_d{d_f} x s (Eq. 25) obeys Eq. 32,
which is Eq. 30 again: it falls exactly like the fine one. We integrate the ODE with
classical RK4 (dt = 1e-4 s, error ~1e-12), run the DEM core for a fine and an s = 3
coarse particle, and plot all three.

# Two-way (a real gas domain)
The same particle in a box of gas that flows up at U = v_t (its one-way terminal
velocity), so a particle at rest in the lab frame is at terminal velocity relative
to the far-field gas. Two things move it:
  * the gas's pressure gradient adds buoyancy rho_g V g (0.12 % of the weight here,
    absent from Eq. 30): the slip against the *local* gas, u(x_p) - v_p, settles at
    the buoyancy-corrected v_t,b, 0.08 % below v_t;
  * the coupled loop deposits the particle's drag into the gas, which slows around
    it by delta u = U - u(x_p); the drag law sees the local, interpolated gas, so
    the particle sinks by delta u and its terminal velocity against the far field,
    U - v_p = delta u + v_t,b, grows by delta u. That deficit is the particle's own
    wake smeared over a cell, ~ F / (rho_g U h^2): it shrinks as the cells grow
    against the particle, one reason unresolved CFD-DEM asks for cells several
    diameters wide.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np

from coupling import CoupledSimulation
from dem_core import ContactLaw, Simulation
from fem_gas import GasProperties, GasSolver, Inlet, box_mesh

RHO_P, D_F, G = 1000.0, 0.002, 9.81          # particle density, fine diameter, gravity
GAS = GasProperties(density=1.2, viscosity=1.8e-5, gravity=(0.0, -G, 0.0))


# ## The reference: Eq. 30 by RK4
def drag_acceleration(speed: float, d: float = D_F) -> float:
    """(3/4) C_d rho_g v^2 / (rho d): the drag deceleration at a falling speed."""
    if speed <= 0.0:
        return 0.0
    re = GAS.density * speed * d / GAS.viscosity
    cd = (0.63 + 4.8 / np.sqrt(re)) ** 2
    return 0.75 * cd * GAS.density * speed ** 2 / (RHO_P * d)


def ode_velocity(times: np.ndarray, h: float = 1e-4) -> np.ndarray:
    def rhs(v):
        return -G + drag_acceleration(-v)

    v, t, out = 0.0, 0.0, []
    for target in times:
        while t < target - 1e-12:
            step = min(h, target - t)
            k1 = rhs(v)
            k2 = rhs(v + 0.5 * step * k1)
            k3 = rhs(v + 0.5 * step * k2)
            k4 = rhs(v + step * k3)
            v += step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            t += step
        out.append(v)
    return np.array(out)


def terminal_velocity(buoyancy: bool = False) -> float:
    """v_t with drag = weight (less the buoyancy rho_g V g, which a real gas's
    pressure gradient adds and Eq. 30 leaves out), by bisection: the drag grows
    monotonically with the speed."""
    net_g = G * (1.0 - GAS.density / RHO_P) if buoyancy else G
    lo, hi = 0.0, 100.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if drag_acceleration(mid) < net_g else (lo, mid)
    return 0.5 * (lo + hi)


# ## One-way: the DEM core, fine and coarse
def dem_velocity(scale: float, times: np.ndarray, dt: float = 3e-6,
                 hold_every: int = 0) -> np.ndarray:
    """The DEM particle's velocity at `times`; hold_every = n > 0 holds the gas force
    over n steps (enable_gas(hold_forces=True)), refreshed as a coupling would."""
    sim = Simulation(ContactLaw(friction=0.0), gravity=GAS.gravity, dt=dt)
    sim.add_particles([[0.0, 0.0, 0.0]], 0.5 * scale * D_F, RHO_P)
    sim.enable_gas("di_felice", GAS.density, GAS.viscosity, hold_forces=hold_every > 0)
    sim.drag_scale[:] = scale  # Eq. 25: C_d at d_f, drag x s
    out = []
    for t in times:
        todo = int(round(t / dt)) - sim.steps
        while todo > 0:
            n = min(todo, hold_every - sim.steps % hold_every) if hold_every else todo
            sim.step(n)
            todo -= n
            if hold_every and sim.steps % hold_every == 0:
                sim.refresh_gas_forces()
        out.append(sim.velocities[0, 1])
    return np.array(out)


# ## Two-way: the coupled loop in an upflow at U = v_t
def two_way(cells_across: int, duration: float = 1.2, gas_dt: float = 4e-3,
            width: float = 0.06, hold_forces: bool = False) -> dict:
    """The particle's steady state in a box of (n, 3n, n) cells of width/n
    (hold_forces: its gas force held over each gas step)."""
    u_far = terminal_velocity()
    v_tb = terminal_velocity(buoyancy=True)
    gm = box_mesh(size=(width, 3 * width, width), cells=(cells_across, 3 * cells_across,
                                                         cells_across))
    gas = GasSolver(gm, GAS, {"inlet": Inlet((0.0, u_far, 0.0)), "outlet": "outlet",
                              "walls": "slip"})
    gas.set_initial_velocity(lambda x: np.vstack([0 * x[0], u_far + 0 * x[0], 0 * x[0]]))
    sim = Simulation(ContactLaw(friction=0.0), gravity=GAS.gravity)
    # centred across, in the middle of a cell for odd n and on a node plane for even n
    sim.add_particles([[0.5 * width, 2.0 * width, 0.5 * width]], 0.5 * D_F, RHO_P)
    sim.enable_gas("di_felice", GAS.density, GAS.viscosity, hold_forces=hold_forces)
    run = CoupledSimulation(sim, gas, gas_dt=gas_dt)
    run.run(duration)
    v_p = float(sim.velocities[0, 1])
    u_local = float(sim.gas_velocity[0, 1])
    return dict(cell_size=width / cells_across, cell_over_d=width / cells_across / D_F,
                v_terminal_one_way=u_far, v_terminal_buoyant=v_tb, v_particle=v_p,
                u_at_particle=u_local, deficit=u_far - u_local, slip_local=u_local - v_p,
                terminal_far_field=u_far - v_p, shift=(u_far - v_p) / u_far - 1.0,
                time=run.time)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=Path("results/falling_particle"))
    args = ap.parse_args()
    args.output.mkdir(parents=True, exist_ok=True)

    times = np.linspace(0.01, 1.5, 60)
    ref, fine, coarse = ode_velocity(times), dem_velocity(1.0, times), dem_velocity(3.0, times)
    err_fine = float(np.abs(fine - ref).max() / np.abs(ref).max())
    err_coarse = float(np.abs(coarse - fine).max() / np.abs(fine).max())
    print(f"one-way: v_t = {terminal_velocity():.4f} m/s; DEM fine vs ODE {err_fine:.2e}, "
          f"coarse (s = 3) vs fine {err_coarse:.2e} (max relative)")
    assert err_fine <= 1e-4 and err_coarse <= 1e-8, "the DEM must reproduce Eq. 30"

    rows = [two_way(n) for n in (3, 5, 7)]
    print(f"\ntwo-way, upflow at U = v_t = {rows[0]['v_terminal_one_way']:.4f} m/s "
          f"(v_t,b = {rows[0]['v_terminal_buoyant']:.4f} with buoyancy):")
    print("   h/d   u(x_p)    v_p    u(x_p)-v_p  U-v_p   shift vs v_t")
    for r in rows:
        print(f"  {r['cell_over_d']:5.1f} {r['u_at_particle']:8.4f} {r['v_particle']:8.4f}"
              f" {r['slip_local']:8.4f} {r['terminal_far_field']:8.4f} {100 * r['shift']:+8.3f} %")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(times, -ref, "k-", label="Eq. 30 (RK4)")
    ax.plot(times[::3], -fine[::3], "o", mfc="none", label=f"DEM, d = {D_F * 1e3:g} mm")
    ax.plot(times[1::3], -coarse[1::3], "x", label="DEM coarse grain, s = 3")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("falling speed [m/s]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.output / "falling_particle.png", dpi=120)
    (args.output / "falling_particle.json").write_text(json.dumps(
        {"one_way": {"error_fine_vs_ode": err_fine, "error_coarse_vs_fine": err_coarse},
         "two_way": rows}, indent=1))
    print(f"\nwrote {args.output}/falling_particle.png and .json")


if __name__ == "__main__":
    main()
