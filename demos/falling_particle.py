# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

"""The paper's falling particle (Eq. 29-32): DEM, coarse grain and the ODE; then two-way coupled."""

# # A falling particle: resolved, coarse grain and the ODE
#
# The paper's analytic test (Eq. 29-32) in two parts: a single sphere falling
# through still gas, where the DEM core must reproduce an ordinary differential
# equation, and the same sphere held in an upflow of real, two-way coupled gas,
# where the gas it slows down shifts its terminal velocity.
#
# Run it with
#
# ```
# python demos/falling_particle.py [--quick] [-o results/falling_particle]
# ```
#
# `--quick` (10-25 s) checks the one-way part and the two-way steady state on
# the coarsest gas box; the full run (1-2 min) adds two finer boxes and
# checks that the gas deficit grows as the cells shrink. Both write a plot and a
# JSON file to the output folder.
#
# ## One-way: the equation of motion
#
# A sphere of diameter $d_f$ and density $\rho_p$ falls from rest through
# quiescent gas ($\varepsilon = 1$) under gravity and drag. With $y$ up and
# $v = v_y < 0$, Eq. 30 reads
#
# $$
# \frac{dv}{dt} = -g + \frac{3}{4} \, C_d(Re) \, \frac{\rho_g v^2}{\rho_p d_f},
# \qquad C_d = \left(0.63 + \frac{4.8}{\sqrt{Re}}\right)^2,
# \qquad Re = \frac{\rho_g |v| d_f}{\eta},
# $$
#
# the Di Felice drag law at $\varepsilon = 1$. A coarse particle of diameter
# $d_c = s\, d_f$, whose drag is $C_d$ evaluated at $d_f$ times $s$ (Eq. 25), obeys
# Eq. 32, which is Eq. 30 again: it falls exactly like the fine one.
#
# The particle: $\rho_p = 1000$ kg/m³ (Table 1), $d_f = 2$ mm, in air
# ($\rho_g = 1.2$ kg/m³, $\eta = 1.8 \times 10^{-5}$ Pa s).

# +
from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import dolfinx_solver  # noqa: F401  (before dolfinx)
import numpy as np

from coupling import CoupledSimulation
from dem_core import ContactLaw, Simulation, TimeStepWarning
from fem_gas import GasProperties, GasSolver, Inlet, box_mesh

RHO_P, D_F, G = 1000.0, 0.002, 9.81          # particle density, fine diameter, gravity
GAS = GasProperties(density=1.2, viscosity=1.8e-5, gravity=(0.0, -G, 0.0))
# -

# ## The reference: Eq. 30 by RK4
#
# The drag deceleration $\frac34 C_d \rho_g v^2 / (\rho_p d)$ is written out below,
# independently of the C++ core, and the ODE is integrated by classical RK4 at
# $\Delta t = 10^{-4}$ s (error $\sim 10^{-12}$). The terminal velocity $v_t$, where
# the drag equals the weight, follows by bisection (the drag grows monotonically
# with the speed).


# +
def drag_acceleration(speed: float, d: float = D_F, eps: float = 1.0) -> float:
    """(3/4) C_d rho_g v^2 eps^(2 - chi) / (rho d): the drag deceleration at a falling
    speed, with Di Felice's voidage function at a gas fraction eps (1: Eq. 30;
    Re = rho_g eps v d / eta, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2))."""
    if speed <= 0.0:
        return 0.0
    re = GAS.density * eps * speed * d / GAS.viscosity
    cd = (0.63 + 4.8 / np.sqrt(re)) ** 2
    chi = 3.7 - 0.65 * np.exp(-0.5 * (1.5 - np.log10(re)) ** 2)
    return 0.75 * cd * GAS.density * speed ** 2 * eps ** (2.0 - chi) / (RHO_P * d)


def ode_velocity(times: np.ndarray, h: float = 1e-4) -> np.ndarray:
    """v_y(t) of Eq. 30 from rest, by RK4 with step h, at `times`."""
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


def terminal_velocity(buoyancy: bool = False, eps: float = 1.0,
                      support: float | None = None) -> float:
    """v_t with drag = weight less the gas's pressure-gradient force: none (Eq. 30),
    the buoyancy rho_g V g a real gas's hydrostatic gradient adds (buoyancy), or V
    times `support` = -dp/dy [Pa/m]; at a gas fraction eps. By bisection: the drag
    grows monotonically with the speed."""
    lift = support if support is not None else (GAS.density * G if buoyancy else 0.0)
    net_g = G - lift / RHO_P
    lo, hi = 0.0, 100.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if drag_acceleration(mid, eps=eps) < net_g else (lo, mid)
    return 0.5 * (lo + hi)
# -

# ## One-way: the DEM core, fine and coarse
#
# One particle in a `dem_core.Simulation` with the Di Felice drag switched on and
# no gas solver: the gas is at rest, $\varepsilon = 1$. For the coarse grain the
# particle is $s$ times larger and `drag_scale` multiplies its drag by $s$ (Eq. 25).
# `hold_every = n` holds the gas force over $n$ DEM steps, refreshed as a coupling
# would refresh it (`enable_gas(hold_forces=True)`).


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


# ## Two-way: the particle in a real gas
#
# The same particle sits in a box of gas (width $w = 6$ cm, height $3w$, $n \times
# 3n \times n$ hexahedra, slip side walls) that enters through the base at
# $U = v_t$. A particle at rest in the lab frame is then at its terminal velocity
# relative to the far-field gas. Two effects move it off $v_t$:
#
# * the gas's pressure gradient adds the buoyancy $\rho_g V g$ (0.12 % of the
#   particle's weight, absent from Eq. 30): the slip against the *local* gas,
#   $u(x_p) - v_p$, settles at the buoyancy-corrected $v_{t,b}$, 0.07 % below
#   $v_t$ (both by `terminal_velocity` above);
# * the coupled loop deposits the particle's drag $F$ into the gas, which slows
#   around it by the deficit $\delta u = U - u(x_p)$. The drag law sees the local,
#   interpolated gas, so the particle sinks until its slip is $v_{t,b}$ again, and
#   its terminal velocity against the far field grows by the deficit:
#
# $$
# U - v_p = v_{t,b} + \delta u, \qquad \delta u \sim \frac{F}{\rho_g U h^2}.
# $$
#
# The deficit is the particle's own wake smeared over a cell of size $h$: it
# shrinks as the cells grow against the particle, one reason unresolved CFD-DEM
# asks for cells several diameters wide.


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
    eps, support = float(sim.gas_fraction[0]), -float(sim.pressure_gradient[0, 1])
    return dict(cell_size=width / cells_across, cell_over_d=width / cells_across / D_F,
                v_terminal_one_way=u_far, v_terminal_buoyant=v_tb, v_particle=v_p,
                eps_at_particle=eps, support_at_particle=support,
                v_terminal_local=terminal_velocity(eps=eps, support=support),
                u_at_particle=u_local, deficit=u_far - u_local, slip_local=u_local - v_p,
                terminal_far_field=u_far - v_p, shift=(u_far - v_p) / u_far - 1.0,
                time=run.time)


# ## The runs
#
# One-way: the ODE, the fine DEM particle and an $s = 3$ coarse grain, sampled 60
# times over 1.5 s (about 2.5 particle response times $v_t / g$). Two-way: the box
# with $n = 3$ cells across ($h = 10\,d$) and, with `--quick` left out, also
# $n = 5$ and $7$ ($h = 6\,d$ and $4.3\,d$); then $n = 3$ again with the gas force
# held over each gas step.


def simulate(quick: bool) -> dict:
    # a lone particle has no contact to resolve: t_c's step warning does not apply
    warnings.simplefilter("ignore", TimeStepWarning)
    times = np.linspace(0.01, 1.5, 60)
    ref, fine, coarse = ode_velocity(times), dem_velocity(1.0, times), dem_velocity(3.0, times)
    one_way = {"times": times.tolist(), "ode": ref.tolist(), "fine": fine.tolist(),
               "coarse": coarse.tolist(), "v_terminal": terminal_velocity(),
               "error_fine_vs_ode": float(np.abs(fine - ref).max() / np.abs(ref).max()),
               "error_coarse_vs_fine": float(np.abs(coarse - fine).max() / np.abs(fine).max())}
    rows = [two_way(n) for n in ((3,) if quick else (3, 5, 7))]
    return {"one_way": one_way, "two_way": rows, "two_way_held": two_way(3, hold_forces=True)}


def report(result: dict, output: Path) -> None:
    one, rows = result["one_way"], result["two_way"]
    print(f"one-way: v_t = {one['v_terminal']:.4f} m/s; DEM fine vs ODE "
          f"{one['error_fine_vs_ode']:.2e}, coarse (s = 3) vs fine "
          f"{one['error_coarse_vs_fine']:.2e} (max relative)")
    print(f"two-way, upflow at U = v_t = {rows[0]['v_terminal_one_way']:.4f} m/s "
          f"(v_t,b = {rows[0]['v_terminal_buoyant']:.4f} with buoyancy):")
    print("   h/d   u(x_p)    v_p    u(x_p)-v_p  U-v_p   shift vs v_t")
    for r in rows + [result["two_way_held"]]:
        print(f"  {r['cell_over_d']:5.1f} {r['u_at_particle']:8.4f} {r['v_particle']:8.4f}"
              f" {r['slip_local']:8.4f} {r['terminal_far_field']:8.4f} {100 * r['shift']:+8.3f} %")
    print("  (the last row: h = 10 d with the gas force held over each gas step)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = np.array(one["times"])
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t, -np.array(one["ode"]), "k-", label="Eq. 30 (RK4)")
    ax.plot(t[::3], -np.array(one["fine"])[::3], "o", mfc="none",
            label=f"DEM, d = {D_F * 1e3:g} mm")
    ax.plot(t[1::3], -np.array(one["coarse"])[1::3], "x", label="DEM coarse grain, s = 3")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("falling speed [m/s]")
    ax.legend()
    fig.tight_layout()
    output.mkdir(parents=True, exist_ok=True)
    fig.savefig(output / "falling_particle.png", dpi=120)
    (output / "falling_particle.json").write_text(json.dumps(result, indent=1))
    print(f"wrote {output}/falling_particle.png and .json")


# ## The checks
#
# *One-way.* The DEM's velocity Verlet evaluates the drag at the half-kicked
# velocity, a first-order error of order $\Delta t / \tau_p$ with
# $\tau_p = v_t / g \approx 0.59$ s and $\Delta t = 3$ µs, i.e. $\sim 10^{-5}$: the
# fine particle must follow the ODE within $10^{-4}$ (relative to the largest
# speed; measured: $2.4 \times 10^{-6}$). The coarse grain obeys the same
# equation, so it must match the fine particle to rounding, within $10^{-8}$
# (measured: $\sim 10^{-16}$). And the ODE itself must approach $v_t$ from below:
# after 1.5 s, between 95 % and 100 % of it (for pure Newton drag
# $v = v_t \tanh(g t / v_t)$ gives 98.7 %; measured: 98.1 %).
#
# *Two-way.* The local slip must equal the terminal velocity of the gas the particle
# sees, `v_terminal_local`: Di Felice's drag at its own gas fraction $\varepsilon_p$
# (its volume deposited into the P1 field) against its weight less the force of the
# local pressure gradient (the hydrostatic one plus the share carrying the drag it
# deposits), within $10^{-4}$ relative. What is left is the unfinished relaxation:
# the linearised response time is $v_t / (g \, d\ln F / d\ln v) = 0.33$ s
# ($F \propto v^{1.79}$ at $Re = 776$), so after 1.2 s about $e^{-3.6}$ of the
# initial $10^{-3}$ is left; measured: $+0.7 \times 10^{-5}$ at $h = 10\,d$, forces
# held or not, and $-2.7 \times 10^{-5}$ at $h = 6\,d$. Against $v_{t,b}$ at
# $\varepsilon = 1$ the slip sits lower by about $1.5 (1 - \varepsilon_p)$, Di
# Felice's voidage factor: $-1.4 \times 10^{-4}$ and $-5.5 \times 10^{-4}$. In the
# finest box ($h = 4.3\,d$) the slip is not checked. The deficit must be
# positive and, in the full run, grow as the cells shrink: at $h = 6\,d$ more
# than 1.5 times that at $h = 10\,d$ (the $1/h^2$ estimate gives 2.8; measured:
# 2.3), and larger still at $h = 4.3\,d$ (measured: 5.0 times).


def check(result: dict, quick: bool) -> None:
    one = result["one_way"]
    assert one["error_fine_vs_ode"] <= 1e-4, one["error_fine_vs_ode"]
    assert one["error_coarse_vs_fine"] <= 1e-8, one["error_coarse_vs_fine"]
    assert 0.95 < -one["ode"][-1] / one["v_terminal"] < 1.0, one["ode"][-1]
    rows = result["two_way"] + [result["two_way_held"]]
    for r in rows:
        if r["cell_over_d"] > 5.0:  # h = 10 d and 6 d
            assert abs(r["slip_local"] / r["v_terminal_local"] - 1.0) < 1e-4, r
        assert r["deficit"] > 0.0, r
    if not quick:
        deficits = [r["deficit"] for r in result["two_way"]]
        assert deficits[1] > 1.5 * deficits[0] and deficits[2] > deficits[1], deficits
    print("checks passed: DEM = Eq. 30, coarse grain = fine, slip = v_t,b, deficit > 0"
          + ("" if quick else ", deficit grows as h shrinks"))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the coarsest gas box only (tests)")
    ap.add_argument("-o", "--output", type=Path, default=Path("results/falling_particle"))
    args = ap.parse_args()
    result = simulate(args.quick)
    report(result, args.output)
    check(result, args.quick)
    summary = {k: v for k, v in result["one_way"].items()
               if k not in ("times", "ode", "fine", "coarse")}
    print("RESULT " + json.dumps({"one_way": summary, "two_way": result["two_way"],
                                  "two_way_held": result["two_way_held"]}))
