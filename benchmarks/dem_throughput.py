"""DEM throughput: particle-steps per second and memory, ours and LIGGGHTS 3.8.0.

Scenes (the paper's box 0.102 x 0.306 x 0.102 m, six plane walls, Table 1 contact
parameters, dt = t_c/20, skin 0.1 d):
  settle6  10,374 particles of 6 mm on a lattice filling the box, 1 s simulated while
           they fall and settle;
  dense3   a settled, dense bed of 3 mm particles (settled untimed by us first, cached
           in benchmarks/work/), timed over a fixed number of steps.
With --peer liggghts both codes start from the identical state (same file contents),
contact law (hooke/stiffness, absolute damping equal to ours per contact type, no
attraction), dt, skin, walls and steps. Results: benchmarks/results/dem_throughput.json.
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path

import numpy as np

from dem_core import ContactLaw, Simulation

HERE = Path(__file__).resolve().parent
BOX_LO, BOX_HI = np.zeros(3), np.array([0.102, 0.306, 0.102])
LAW = ContactLaw(stiffness=1.0e4, restitution=0.5, friction=0.1)
DENSITY = 1000.0


def lattice(n: int, d: float, pitch: float, top: float, seed: int = 1) -> np.ndarray:
    """n centres on a square lattice of the given pitch, filled upwards from y = d,
    every layer a full pitch x pitch grid over the box cross-section."""
    per = int((BOX_HI[0] - d) / pitch) + 1
    start = 0.5 * (BOX_HI[0] - (per - 1) * pitch)
    g = start + pitch * np.arange(per)
    gx, gz = np.meshgrid(g, g, indexing="ij")
    layers = -(-n // gx.size)
    if d + (layers - 1) * pitch > top:
        raise ValueError("lattice does not fit in the box")
    y = d + pitch * np.arange(layers)
    pts = np.array([(x, yy, z) for yy in y for x, z in zip(gx.ravel(), gz.ravel())])[:n]
    pts[:, [0, 2]] += np.random.default_rng(seed).uniform(-0.02, 0.02, (n, 2)) * (pitch - d)
    return pts


def make_sim(x, v, d, law: ContactLaw = LAW) -> Simulation:
    sim = Simulation(law, skin=0.1 * d)
    sim.add_box(BOX_LO, BOX_HI)
    sim.add_particles(x, 0.5 * d, DENSITY, v)
    return sim


def dense_bed(d: float, n: int, settle_s: float) -> tuple[np.ndarray, np.ndarray]:
    cache = HERE / "work" / f"dense_{d * 1e3:g}mm_{n}.npz"
    if cache.exists():
        data = np.load(cache)
        return data["x"], data["v"]
    print(f"  settling the dense {d * 1e3:g} mm bed once (untimed, cached in {cache})")
    sim = make_sim(lattice(n, d, 1.04 * d, BOX_HI[1] - d), np.zeros((n, 3)), d)
    sim.run(settle_s)
    cache.parent.mkdir(exist_ok=True)
    np.savez(cache, x=sim.positions, v=sim.velocities)
    return sim.positions.copy(), sim.velocities.copy()


def rss_mb() -> float:
    """Resident memory of this process now [MiB] (not the peak: the difference before
    and after building a scene is what the scene holds)."""
    with open("/proc/self/status") as f:
        kb = next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))
    return kb / 1024.0


def time_ours(x, v, d, steps: int) -> dict:
    base = rss_mb()
    sim = make_sim(x, v, d)
    sim.step(0)  # forces and neighbour list at t = 0, as LIGGGHTS' setup
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    now = rss_mb()
    return dict(wall_s=wall, particle_steps_per_s=len(x) * steps / wall,
                peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                bytes_per_particle=sim.memory_bytes / len(x),
                rss_growth_bytes_per_particle=(now - base) * 2**20 / len(x), dt=sim.dt,
                neighbor_builds=sim.neighbor_list_builds)


def time_liggghts(x, v, d, steps: int, dt: float) -> dict:
    from benchmarks.peers.liggghts import run_liggghts

    m = DENSITY * np.pi / 6.0 * d ** 3
    gn_pair, gn_wall = LAW.damping(0.5 * m), LAW.damping(m)
    ratio = LAW.tangential_damping_ratio
    res = run_liggghts(x, v, np.full(len(x), 0.5 * d), DENSITY, BOX_LO, BOX_HI,
                       kn=LAW.stiffness, kt=LAW.stiffness, gamma_n=gn_pair,
                       gamma_t=ratio * gn_pair, friction=LAW.friction, dt=dt, steps=steps,
                       skin=0.1 * d, workdir=str(HERE / "work" / "liggghts"),
                       gamma_n_wall=gn_wall, gamma_t_wall=ratio * gn_wall)
    return dict(code=f"LIGGGHTS {res['version']}", wall_s=res["loop_wall_s"],
                particle_steps_per_s=len(x) * steps / res["loop_wall_s"],
                peak_rss_mb=res["peak_rss_mb"],
                bytes_per_particle=res["peak_rss_mb"] * 2**20 / len(x),
                final_mean_y=float(res["positions"][:, 1].mean()))


def friction_cost(x, v, d, steps: int) -> dict:
    """Same settled bed and steps with mu = 0.1 and mu = 0: what friction (tangential
    history, torques, rotation) costs, and that switching it off saves it."""
    rates = {}
    for mu in (LAW.friction, 0.0):
        sim = make_sim(x, v, d, ContactLaw(stiffness=LAW.stiffness,
                                           restitution=LAW.restitution, friction=mu))
        sim.step(0)
        t0 = time.perf_counter()
        sim.step(steps)
        rates[f"mu={mu:g}"] = len(x) * steps / (time.perf_counter() - t0)
    return dict(scene="dense3", steps=steps, particle_steps_per_s=rates,
                speedup_without_friction=rates["mu=0"] / rates[f"mu={LAW.friction:g}"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--peer", choices=["liggghts"], default=None)
    ap.add_argument("--dense-steps", type=int, default=2000)
    ap.add_argument("--settle-time", type=float, default=1.0)
    ap.add_argument("--quick", action="store_true", help="small scenes, for a smoke test")
    args = ap.parse_args()
    scenes = []
    n6, n3 = (2000, 8000) if args.quick else (10374, 83000)
    d6 = 0.006
    x6 = lattice(n6, d6, 1.05 * d6, BOX_HI[1] - 0.5 * d6)
    v6 = np.random.default_rng(2).normal(0.0, 0.01, x6.shape)
    dt6 = LAW.contact_time(0.5 * DENSITY * np.pi / 6 * d6 ** 3) / 20.0
    scenes.append(("settle6", x6, v6, d6, int(round(args.settle_time / dt6)), 1))
    x3, v3 = dense_bed(0.003, n3, settle_s=0.05 if args.quick else 0.15)
    scenes.append(("dense3", x3, v3, 0.003, args.dense_steps, 3))

    results = []
    for name, x, v, d, steps, repeats in scenes:
        print(f"{name}: {len(x)} particles of {d * 1e3:g} mm, {steps} steps, "
              f"{repeats} interleaved run(s) per code, fastest kept")
        ours_runs, peer_runs = [], []
        for _ in range(repeats):  # interleaved, so both codes see the same machine load
            ours_runs.append(time_ours(x, v, d, steps))
            if args.peer:
                peer_runs.append(time_liggghts(x, v, d, steps, ours_runs[-1]["dt"]))
        ours = min(ours_runs, key=lambda r: r["wall_s"])
        rec = dict(scene=name, particles=len(x), steps=steps, dt=ours["dt"], diameter=d,
                   runs_wall_s=[r["wall_s"] for r in ours_runs],
                   **{k: ours[k] for k in ("wall_s", "particle_steps_per_s", "peak_rss_mb",
                                           "bytes_per_particle", "rss_growth_bytes_per_particle",
                                           "neighbor_builds")})
        print(f"  gasgrain  {ours['particle_steps_per_s']:.3g} particle-steps/s "
              f"({ours['wall_s']:.1f} s), {ours['bytes_per_particle']:.0f} B/particle")
        if args.peer:
            peer = min(peer_runs, key=lambda r: r["wall_s"])
            rec["peer"] = dict(peer, runs_wall_s=[r["wall_s"] for r in peer_runs])
            rec["ratio_ours_over_peer"] = ours["particle_steps_per_s"] / peer["particle_steps_per_s"]
            print(f"  {peer['code']}  {peer['particle_steps_per_s']:.3g} particle-steps/s "
                  f"({peer['wall_s']:.1f} s); ratio ours/LIGGGHTS = "
                  f"{rec['ratio_ours_over_peer']:.2f}")
        results.append(rec)
    fc = friction_cost(x3, v3, 0.003, min(args.dense_steps, 1000))
    print(f"friction off: {fc['speedup_without_friction']:.2f}x the throughput of mu = 0.1")
    out = HERE / "results" / ("dem_throughput_quick.json" if args.quick else "dem_throughput.json")
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(dict(threads=1, results=results, friction_cost=fc), indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
