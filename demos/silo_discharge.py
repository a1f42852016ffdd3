"""A DEM-only silo discharge through a floor orifice, against Beverloo's law.

The vessel is meshes.hopper.silo: a cylinder of radius R with a flat floor and a
central orifice of diameter D_o. Its "floor" and "walls" facets are the particle
walls (TriangleSurface.from_file(..., groups=...)); the orifice is a hole. No gas is
solved, and nothing of the gas stack is even imported: a DEM-only scene pays for
nothing it does not use.

1. Fill: spheres of diameter d on a jittered lattice inside the cylinder, released
   onto a temporary floor plane (which also closes the orifice), settled.
2. Discharge: the run continues from that state (dem_core.state) without the plane.
   Particles that fall a diameter below the floor are removed and counted.
3. Beverloo et al. (1961) for the mass flow rate of a flat-bottomed silo,

       W = C rho_b sqrt(g) (D_o - k d)^(5/2),

   with the bulk density rho_b = rho_p (1 - eps) of the settled fill, C = 0.58 and
   k between 1.4 and 2.9 (the empirical range; Nedderman 1992). The measured W is the
   slope of discharged mass against time between 20 % and 60 % of the fill gone.

Run: `python demos/silo_discharge.py` (~8 min here), `--quick` for the short version
the tests run (~30 s).
"""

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


def silo_walls(radius: float, height: float, orifice_radius: float, h: float) -> TriangleSurface:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "silo.msh"
        gmsh.initialize(interruptible=False)
        gmsh.option.setNumber("General.Terminal", 0)
        try:
            silo(radius=radius, height=height, orifice_radius=orifice_radius, h=h, path=path)
        finally:
            gmsh.finalize()
        return TriangleSurface.from_file(path, groups=["floor", "walls"])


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
    t, n = np.array(gone_t), np.array(gone_n)
    window = (n >= 0.2 * n0) & (n <= 0.6 * n0)
    mass = RHO_P * math.pi / 6 * d ** 3
    rate = float(np.polyfit(t[window], n[window], 1)[0] * mass) if window.sum() > 2 else None
    d_o = 2 * orifice_radius
    beverloo = [BEVERLOO_C * rho_b * math.sqrt(9.81) * (d_o - k * d) ** 2.5 for k in BEVERLOO_K]
    return dict(n=n0, d=d, orifice_diameter=d_o, bulk_density=rho_b, rate_kg_s=rate,
                beverloo_kg_s=beverloo, discharged=int(n[-1]), present=sim.n_particles,
                max_exit_radius=float(max(exit_radius, default=0.0)),
                wall_s=time.perf_counter() - t0, gas_modules_loaded=any(
                    m.split(".")[0] in ("dolfinx", "petsc4py", "fem_gas") for m in sys.modules))


def main() -> None:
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
    print(f"discharge rate {rate}; Beverloo (C = 0.58, k = 2.9 ... 1.4) "
          f"{lo * 1e3:.1f} ... {hi * 1e3:.1f} g/s; wall time {r['wall_s']:.0f} s")
    print("RESULT " + json.dumps(r))


if __name__ == "__main__":
    main()
