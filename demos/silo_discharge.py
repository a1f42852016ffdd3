# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

"""A DEM-only silo discharge through a floor orifice, against Beverloo's law."""

# # Silo discharge against Beverloo's law
#
# A DEM-only scene in a meshed vessel: spheres fill a flat-bottomed cylindrical
# silo and drain through a central orifice in its floor. No gas is solved, and
# nothing of the gas stack (dolfinx, PETSc, `fem_gas`) is even imported: a
# DEM-only scene pays for nothing it does not use.
#
# ```
# python demos/silo_discharge.py [--quick]
# ```
#
# The full run (5,198 spheres of 4 mm, orifice 24 mm, 2.2 s of discharge) takes
# 10-12 min; `--quick` (936 spheres of 5 mm, orifice 30 mm, 0.5 s of discharge)
# about 30 s.
#
# ## The vessel
#
# `meshes.hopper.silo` meshes a cylinder of radius $R$ with a flat floor and a
# central orifice of diameter $D_o$. Its "floor" and "walls" facets become the
# particles' walls (`TriangleSurface.from_file(..., groups=...)`); the orifice is
# a hole in them.

# +
from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import gmsh
import numpy as np

from dem_core import ContactLaw, Simulation, TriangleSurface
from dem_core import state as dem_state
from meshes.hopper import silo

RHO_P = 1000.0
BEVERLOO_C, BEVERLOO_K = 0.58, (1.4, 2.9)
BEVERLOO_C_RANGE = (0.55, 0.65)  # the scatter of C between data sets
# -


def silo_walls(radius: float, height: float, orifice_radius: float, h: float) -> TriangleSurface:
    """The silo's floor and side wall as a triangle surface (gmsh, then read back)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "silo.msh"
        gmsh.initialize(interruptible=False)
        gmsh.option.setNumber("General.Terminal", 0)
        try:
            silo(radius=radius, height=height, orifice_radius=orifice_radius, h=h, path=path)
        finally:
            gmsh.finalize()
        return TriangleSurface.from_file(path, groups=["floor", "walls"])


# ## Fill, settle, discharge
#
# 1. *Fill*: spheres of diameter $d$ on a jittered square lattice (pitch $1.1\,d$)
#    inside the cylinder, released onto a temporary floor plane that also closes
#    the orifice, and settled. Table 1's contacts ($k = 10^4$ N/m, $e = 0.5$,
#    $\mu = 0.1$).
# 2. *Discharge*: the run continues from that state (`dem_core.state`) without the
#    plane. Particles that fall a diameter below the floor are removed and counted,
#    with the radius at which they left.
# 3. *Rate*: the measured mass flow rate $W$ is the slope of the discharged mass
#    against time between 20 % and 60 % of the fill gone.


def lattice_fill(radius: float, d: float, fill_height: float, seed: int = 0) -> np.ndarray:
    """Centres on a square lattice of pitch 1.1 d inside the cylinder, jittered."""
    pitch = 1.1 * d
    a = np.arange(-radius + 0.6 * d, radius - 0.6 * d + 1e-12, pitch)
    ys = np.arange(0.6 * d, fill_height, pitch)
    x, y, z = (g.ravel() for g in np.meshgrid(a, ys, a, indexing="ij"))
    inside = np.hypot(x, z) < radius - 0.6 * d
    pts = np.column_stack([x[inside], y[inside], z[inside]])
    rng = np.random.default_rng(seed)
    pts[:, [0, 2]] += rng.uniform(-0.04, 0.04, (len(pts), 2)) * d
    return pts


def slope(t: np.ndarray, n: np.ndarray, lo: float, hi: float, n0: int) -> float | None:
    """Particles per second between the fractions lo and hi of the fill gone."""
    window = (n >= lo * n0) & (n <= hi * n0)
    return float(np.polyfit(t[window], n[window], 1)[0]) if window.sum() > 2 else None


def run(radius=0.04, height=0.15, orifice_radius=0.012, d=0.004, fill_height=0.10,
        settle_s=0.4, discharge_s=2.2, verbose=True) -> dict:
    law = ContactLaw(stiffness=1e4, restitution=0.5, friction=0.1)  # Table 1
    walls = silo_walls(radius, height, orifice_radius, h=min(0.008, orifice_radius / 2))
    t0 = time.perf_counter()
    # 1. fill and settle on a temporary floor plane that closes the orifice
    filling = Simulation(law)
    filling.add_surface(walls)
    filling.add_plane((0, 0, 0), (0, 1, 0))
    x = lattice_fill(radius, d, fill_height)
    filling.add_particles(x, 0.5 * d, RHO_P)
    filling.run(settle_s)
    n0 = filling.n_particles
    top = np.percentile(filling.positions[:, 1], 98) + 0.5 * d
    rho_b = n0 * RHO_P * math.pi / 6 * d ** 3 / (math.pi * radius ** 2 * top)
    # 2. discharge: the same state, without the plane. Wall springs are keyed by the
    # walls' order, which changes with the plane gone: they are not carried over
    # (the pair springs are).
    state = dem_state.capture(filling)
    for key in ("history_wall_ids", "history_wall_keys", "history_wall_springs",
                "history_wall_normals"):
        state[key] = state[key][:0]
    sim = Simulation(law)
    sim.add_surface(walls)
    dem_state.restore(sim, state)
    gone_t, gone_n = [0.0], [0]
    exit_radius = []
    chunk = max(1, int(round(0.005 / sim.dt)))
    while sim.time < settle_s + discharge_s and sim.n_particles:
        sim.step(chunk)
        below = sim.positions[:, 1] < -d
        if below.any():
            exit_radius.extend(np.hypot(sim.positions[below, 0], sim.positions[below, 2]))
            sim.remove_particles(below)
        gone_t.append(sim.time - settle_s)
        gone_n.append(n0 - sim.n_particles)
        if verbose and len(gone_t) % 40 == 0:
            print(f"  t = {gone_t[-1]:5.2f} s  discharged {gone_n[-1]:5d} of {n0}", flush=True)
    # 3. the rate, and Beverloo's band
    t, n = np.array(gone_t), np.array(gone_n)
    mass = RHO_P * math.pi / 6 * d ** 3
    per_s = slope(t, n, 0.2, 0.6, n0)
    halves = [slope(t, n, 0.2, 0.4, n0), slope(t, n, 0.4, 0.6, n0)]
    d_o = 2 * orifice_radius
    beverloo = [BEVERLOO_C * rho_b * math.sqrt(9.81) * (d_o - k * d) ** 2.5 for k in BEVERLOO_K]
    return dict(n=n0, d=d, orifice_diameter=d_o, bulk_density=rho_b,
                rate_kg_s=None if per_s is None else per_s * mass,
                rate_halves_kg_s=[None if h is None else h * mass for h in halves],
                beverloo_kg_s=beverloo, discharged=int(n[-1]), present=sim.n_particles,
                max_exit_radius=float(max(exit_radius, default=0.0)),
                wall_s=time.perf_counter() - t0, gas_modules_loaded=any(
                    m.split(".")[0] in ("dolfinx", "petsc4py", "fem_gas") for m in sys.modules))


# ## Beverloo's law
#
# Beverloo et al. (1961) correlate the mass flow rate out of a flat-bottomed silo
# as
#
# $$
# W = C \rho_b \sqrt{g} \, (D_o - k d)^{5/2},
# $$
#
# with the bulk density of the settled fill $\rho_b = N m_p / (\pi R^2 H)$ ($N$
# spheres of mass $m_p$ up to the fill's height $H$), $C = 0.58$ and $k$ between
# 1.4 and 2.9, the
# empirical range (Nedderman 1992). The $-k d$ is the "empty annulus": centres
# cannot come closer than about a radius to the orifice's rim. $W$ does not
# depend on the fill height, unlike a liquid's outflow: the arches over the
# orifice carry the weight above them.
#
# ## The checks
#
# * *Beverloo*: the measured $W$ must lie in the band of the law with $C$ over its
#   scatter between data sets, 0.55-0.65, and $k$ over 1.4-2.9. The band is wide
#   ($k$ alone spans a factor 2.7 in the `--quick` silo): the law fixes the order of
#   magnitude and the scaling, not the digits. Measured: 71.6 g/s in the `--quick`
#   silo against 29-78 g/s at $C = 0.58$; 52.4 g/s in the full one against
#   18-48 g/s, 8 % above the upper end at $C = 0.58$ (grains this slippery,
#   $\mu = 0.1$, flow faster than those Beverloo fitted), inside it at $C = 0.65$.
# * *Constant rate* (full run): the rates over 20-40 % and 40-60 % of the fill
#   gone must agree within 15 %, as a rate independent of the fill height must
#   (measured: 53.3 g/s, then 49.4 g/s).
#   Beverloo's law holds while the fill stands higher than about the orifice's
#   width; the `--quick` fill, 50 mm over a 30 mm orifice, drains below that
#   (measured: 81.8 g/s, then 60.6 g/s), so there it is not checked.
# * *Conservation*: every particle is either still in the silo or left through the
#   orifice (its exit radius at most $D_o / 2$), and more than 30 % of the fill has
#   left.
# * *DEM only*: no module of the gas stack was loaded.


def check(r: dict, quick: bool) -> None:
    lo, hi = sorted(r["beverloo_kg_s"])
    c_lo, c_hi = BEVERLOO_C_RANGE
    assert r["rate_kg_s"] is not None, "the discharge never reached 60 % of the fill"
    assert c_lo / BEVERLOO_C * lo <= r["rate_kg_s"] <= c_hi / BEVERLOO_C * hi, r
    if not quick:
        early, late = r["rate_halves_kg_s"]
        assert early and late and abs(late / early - 1.0) < 0.15, r["rate_halves_kg_s"]
    assert r["discharged"] + r["present"] == r["n"] and r["discharged"] > 0.3 * r["n"], r
    assert r["max_exit_radius"] <= 0.5 * r["orifice_diameter"], r
    assert not r["gas_modules_loaded"], "a DEM-only scene imported the gas stack"
    print("checks passed: Beverloo's band, " + ("" if quick else "constant rate, ")
          + "conservation, exit through the orifice, no gas stack")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small fill, short run (tests)")
    args = ap.parse_args()
    kw = dict(radius=0.035, orifice_radius=0.015, d=0.005, fill_height=0.05, settle_s=0.25,
              discharge_s=0.5) if args.quick else {}
    r = run(verbose=not args.quick, **kw)
    lo, hi = sorted(r["beverloo_kg_s"])
    print(f"N = {r['n']}, d = {r['d'] * 1e3:g} mm, D_o = {r['orifice_diameter'] * 1e3:g} mm, "
          f"bulk density {r['bulk_density']:.0f} kg/m^3")
    rate = "-" if r["rate_kg_s"] is None else f"{r['rate_kg_s'] * 1e3:.1f} g/s"
    halves = " / ".join("-" if h is None else f"{h * 1e3:.1f}" for h in r["rate_halves_kg_s"])
    print(f"discharge rate {rate} ({halves} g/s over 20-40 / 40-60 % gone); Beverloo "
          f"(C = 0.58, k = 2.9 ... 1.4) {lo * 1e3:.1f} ... {hi * 1e3:.1f} g/s; wall time "
          f"{r['wall_s']:.0f} s")
    check(r, args.quick)
    print("RESULT " + json.dumps(r))
