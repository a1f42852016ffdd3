"""DEM throughput: particle-steps per second and memory, ours and LIGGGHTS 3.8.0.

Scenes (the paper's box 0.102 x 0.306 x 0.102 m, six plane walls, skin 0.1 d):
  settle6  10,374 particles of 6 mm on a lattice filling the box, 1 s simulated while
           they fall and settle; Table 1 linear law, dt = t_c/20;
  dense3   a settled, dense bed of 3 mm particles (settled untimed by us first, cached
           in benchmarks/work/), timed over a fixed number of steps; linear law;
  dense2   a dense bed of ~307,000 particles of 2 mm, 0.2 m deep: the fluidised-bed
           study's settled 4 mm bed (settled once, cached in results/checkpoints/),
           halved and tiled 2 x 2 x 2 to fill the box's floor to the same height (the
           halved overlaps relax within the first steps), timed as dense3; linear law;
  settle6_hertz  settle6's initial state with Hertz-Mindlin contacts of a soft glass-like
           material and constant rolling torque (gasgrain rolling="constant", LIGGGHTS
           rolling_friction cdt), dt = t_c/20 at 2.5 m/s impacts; the settled bed's
           packing fraction is compared as well as the speed.
With --peer liggghts both codes start from the identical state (same file contents),
contact law (linear rows: hooke/stiffness, absolute damping equal to ours per contact
type; Hertz row: LIGGGHTS given the restitution whose eta equals ours; no attraction),
dt, skin, walls and steps. With --baseline-core DIR the linear scenes are also timed
with another build of the core (DIR holds its `dem_core` package), both cores in child
processes, interleaved. Results: benchmarks/results/dem_throughput.json.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from dem_core import ContactLaw, Simulation

HERE = Path(__file__).resolve().parent
BOX_LO, BOX_HI = np.zeros(3), np.array([0.102, 0.306, 0.102])
LAW = ContactLaw(stiffness=1.0e4, restitution=0.5, friction=0.1)
DENSITY = 1000.0
# Glass-like, Young's modulus lowered to 5 MPa for a practical dt (t_c ~ 0.6 ms).
GLASS = dict(density=2500.0, youngs_modulus=5.0e6, poisson_ratio=0.3, restitution=0.5,
             friction=0.5, rolling_friction=0.1)
# Largest impact speed: free fall over the box height, sqrt(2 g 0.306) = 2.45 m/s.
IMPACT_VELOCITY = 2.5
LINEAR_SCENES = ("settle6", "dense3", "dense2")
SCENES = LINEAR_SCENES + ("settle6_hertz",)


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


def make_sim(x, v, d, law=LAW, density: float = DENSITY) -> Simulation:
    """law: a ContactLaw or ContactModel; dt is the law's default."""
    sim = Simulation(law, skin=0.1 * d)
    sim.add_box(BOX_LO, BOX_HI)
    sim.add_particles(x, 0.5 * d, density, v)
    return sim


def hertz_model():
    """Hertz-Mindlin with constant rolling torque; walls of the same material."""
    from dem_core import ContactModel, Material  # imported here: older cores lack them

    return ContactModel([Material("glass", **GLASS)], law="hertz_mindlin", rolling="constant",
                        impact_velocity=IMPACT_VELOCITY)


def packing(x: np.ndarray, radius: float, top_fraction: float = 0.05) -> dict:
    """Packing of a settled monodisperse bed (gravity along -y), the same for both codes.

    packing_fraction: solid volume / (box cross-section x bed height), the bed height
    being the mean height of the highest top_fraction of centres plus one radius.
    bulk_fraction: solid volume fraction of the slab from 4 d above the floor to 4 d
    below that height, the spheres cut exactly by the slab planes (the volume of a
    sphere between heights a and b about its centre is pi [r^2 z - z^3/3]_a^b), free of
    the floor's ordering and the rough surface.
    """
    y = np.sort(x[:, 1])
    k = max(1, int(round(top_fraction * len(y))))
    height = float(y[-k:].mean() + radius - BOX_LO[1])
    area = float((BOX_HI[0] - BOX_LO[0]) * (BOX_HI[2] - BOX_LO[2]))
    solid = len(y) * 4.0 / 3.0 * np.pi * radius ** 3
    lo, hi = BOX_LO[1] + 8.0 * radius, BOX_LO[1] + height - 8.0 * radius
    a = np.clip(lo - y, -radius, radius)
    b = np.clip(hi - y, -radius, radius)
    cut = np.pi * ((radius ** 2 * b - b ** 3 / 3.0) - (radius ** 2 * a - a ** 3 / 3.0))
    return dict(packing_fraction=solid / (area * height), bed_height=height,
                bulk_fraction=float(cut.sum() / (area * (hi - lo))), bulk_slab=[lo, hi])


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


def dense2_bed() -> tuple[np.ndarray, np.ndarray]:
    """The settled 4 mm bed of the paper's box at half scale, eight copies side by side
    and on top of each other; at rest."""
    from gasgrain.cases import Case
    from gasgrain.fluidised_bed import settled_bed
    from gasgrain.scene import load

    root = HERE.parent
    bed = settled_bed(load(root / "demos" / "scenes" / "fluidised_bed.toml"), Case(0.004, 0.004),
                      root / "results" / "checkpoints")
    half = 0.5 * bed["x"]
    top = float((half[:, 1] + 0.5 * bed["r"]).max())  # the upper copies rest on this
    shifts = [np.array([i * 0.5 * BOX_HI[0], k * top, j * 0.5 * BOX_HI[2]])
              for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    x = np.concatenate([half + s for s in shifts])
    return x, np.zeros_like(x)


def rss_mb() -> float:
    """Resident memory of this process now [MiB] (not the peak: the difference before
    and after building a scene is what the scene holds)."""
    with open("/proc/self/status") as f:
        kb = next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))
    return kb / 1024.0


def time_ours(x, v, d, steps: int, law=LAW, density: float = DENSITY) -> dict:
    base = rss_mb()
    sim = make_sim(x, v, d, law, density)
    sim.step(0)  # forces and neighbour list at t = 0, as LIGGGHTS' setup
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    now = rss_mb()
    return dict(wall_s=wall, particle_steps_per_s=len(x) * steps / wall,
                peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                bytes_per_particle=sim.memory_bytes / len(x),
                rss_growth_bytes_per_particle=(now - base) * 2**20 / len(x), dt=sim.dt,
                neighbor_builds=sim.neighbor_list_builds, positions=sim.positions.copy(),
                max_speed=float(np.linalg.norm(sim.velocities, axis=1).max()))


def _peer_record(res, n: int, steps: int) -> dict:
    return dict(code=f"LIGGGHTS {res['version']}", wall_s=res["loop_wall_s"],
                particle_steps_per_s=n * steps / res["loop_wall_s"],
                peak_rss_mb=res["peak_rss_mb"],
                bytes_per_particle=res["peak_rss_mb"] * 2**20 / n,
                final_mean_y=float(res["positions"][:, 1].mean()), positions=res["positions"],
                max_speed=float(np.linalg.norm(res["velocities"], axis=1).max()))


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
    return _peer_record(res, len(x), steps)


def liggghts_hertz_restitution() -> tuple[float, float]:
    """(eta, LIGGGHTS input e): the Tsuji-form eta whose clamped law rebounds with our e,
    and the restitution that makes LIGGGHTS use that eta, so that both laws are one."""
    from benchmarks.peers.liggghts import eta_for_restitution, restitution_for_eta

    eta = eta_for_restitution(GLASS["restitution"])
    return eta, restitution_for_eta(eta)


def time_liggghts_hertz(x, v, d, steps: int, dt: float) -> dict:
    from benchmarks.peers.liggghts import run_liggghts_hertz

    res = run_liggghts_hertz(x, v, np.full(len(x), 0.5 * d), GLASS["density"], BOX_LO, BOX_HI,
                             GLASS["youngs_modulus"], GLASS["poisson_ratio"],
                             liggghts_hertz_restitution()[1], GLASS["friction"],
                             GLASS["rolling_friction"], dt=dt, steps=steps, skin=0.1 * d,
                             workdir=str(HERE / "work" / "liggghts_hertz"))
    return _peer_record(res, len(x), steps)


# A child process that times one scene with the dem_core found first on sys.path (argv[1],
# or the installed one when empty), so that two builds of the core never meet in one process.
_CHILD = """
import json, sys
if sys.argv[1]:
    sys.path.insert(0, sys.argv[1])
import numpy as np, dem_core
from benchmarks.dem_throughput import time_ours
s = np.load(sys.argv[2])
r = time_ours(s["x"], s["v"], float(s["d"]), int(s["steps"]))
import hashlib
r["positions_sha256"] = hashlib.sha256(r.pop("positions").tobytes()).hexdigest()
print(json.dumps(dict(r, core=dem_core.__file__)))
"""


def time_core(core_dir: str, state: Path) -> dict:
    """Times the scene saved in `state` in a child process (the repository root on its
    path through cwd), with the core in core_dir, or with this process's when empty."""
    out = subprocess.run([sys.executable, "-c", _CHILD, core_dir, str(state)], cwd=HERE.parent,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def compare_cores(name, x, v, d, steps: int, repeats: int, baseline: str) -> dict:
    """Throughput of this process's core against the baseline build on one scene, each in
    its own child process, alternating which goes first; the fastest run of each kept."""
    state = HERE / "work" / f"baseline_{name}.npz"
    state.parent.mkdir(exist_ok=True)
    np.savez(state, x=x, v=v, d=d, steps=steps)
    runs = {"new": [], "old": []}
    for i in range(repeats):
        for which in (("new", "old") if i % 2 == 0 else ("old", "new")):
            runs[which].append(time_core("" if which == "new" else baseline, state))
    best = {k: max(r["particle_steps_per_s"] for r in rs) for k, rs in runs.items()}
    identical = len({r["positions_sha256"] for rs in runs.values() for r in rs}) == 1
    print(f"  cores: new {best['new']:.3g}, old {best['old']:.3g} particle-steps/s, "
          f"new/old = {best['new'] / best['old']:.3f}; final positions "
          f"{'bit-identical' if identical else 'DIFFER'} across all runs of both")
    return dict(scene=name, steps=steps, new_core=runs["new"][0]["core"],
                old_core=runs["old"][0]["core"],
                new_runs_wall_s=[r["wall_s"] for r in runs["new"]],
                old_runs_wall_s=[r["wall_s"] for r in runs["old"]],
                particle_steps_per_s=best, ratio_new_over_old=best["new"] / best["old"],
                positions_bit_identical=identical)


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


def memory_at(n: int) -> dict:
    """The core's heap per particle on benchmarks/cost_growth.py's lattice bed of n
    3 mm spheres (six walls, Table 1's law) after its warm-up steps: each particle's
    state, its listed pairs and, for the particles touching a wall, their wall slots."""
    from benchmarks import cost_growth

    x, hi = cost_growth.lattice_bed(n)
    sim = Simulation(LAW, skin=0.1 * cost_growth.D)
    sim.add_box(np.zeros(3), hi)
    sim.add_particles(x, 0.5 * cost_growth.D, DENSITY)
    sim.step(cost_growth.WARMUP)
    rec = dict(particles=n, steps=cost_growth.WARMUP, bytes_per_particle=sim.memory_bytes / n,
               contacts_per_particle=sim.n_contacts / n)
    print(f"memory at {n} particles: {rec['bytes_per_particle']:.0f} B/particle")
    return rec


def _commit(path: Path) -> str | None:
    out = subprocess.run(["git", "-C", str(path), "rev-parse", "HEAD"], capture_output=True,
                         text=True)
    return out.stdout.strip() or None


def _strip(run: dict) -> dict:
    return {k: val for k, val in run.items() if k != "positions"}


def run_scene(name, x, v, d, steps: int, repeats: int, peer: str | None) -> dict:
    """Times one scene in gasgrain (and the peer, interleaved); the Hertz row also
    compares the settled beds' packing."""
    hertz = name.endswith("_hertz")
    law, rho = (hertz_model(), GLASS["density"]) if hertz else (LAW, DENSITY)
    peer_run = time_liggghts_hertz if hertz else time_liggghts
    print(f"{name}: {len(x)} particles of {d * 1e3:g} mm, {steps} steps, "
          f"{repeats} interleaved run(s) per code, fastest kept")
    ours_runs, peer_runs = [], []
    for _ in range(repeats):  # interleaved, so both codes see the same machine load
        ours_runs.append(time_ours(x, v, d, steps, law, rho))
        if peer:
            peer_runs.append(peer_run(x, v, d, steps, ours_runs[-1]["dt"]))
    ours = min(ours_runs, key=lambda r: r["wall_s"])
    rec = dict(scene=name, particles=len(x), steps=steps, dt=ours["dt"], diameter=d,
               runs_wall_s=[r["wall_s"] for r in ours_runs],
               **{k: ours[k] for k in ("wall_s", "particle_steps_per_s", "peak_rss_mb",
                                       "bytes_per_particle", "rss_growth_bytes_per_particle",
                                       "neighbor_builds", "max_speed")})
    print(f"  gasgrain  {ours['particle_steps_per_s']:.3g} particle-steps/s "
          f"({ours['wall_s']:.1f} s), {ours['bytes_per_particle']:.0f} B/particle")
    if hertz:
        eta, e_peer = liggghts_hertz_restitution()
        rec.update(material=GLASS, impact_velocity=IMPACT_VELOCITY, eta=eta,
                   liggghts_restitution_input=e_peer, packing=packing(ours["positions"], 0.5 * d))
        print(f"  gasgrain  packing fraction {rec['packing']['packing_fraction']:.4f} "
              f"(bulk {rec['packing']['bulk_fraction']:.4f}), "
              f"max speed {ours['max_speed']:.3g} m/s")
    if not peer:
        return rec
    best = min(peer_runs, key=lambda r: r["wall_s"])
    rec["peer"] = dict(_strip(best), runs_wall_s=[r["wall_s"] for r in peer_runs])
    rec["ratio_ours_over_peer"] = ours["particle_steps_per_s"] / best["particle_steps_per_s"]
    print(f"  {best['code']}  {best['particle_steps_per_s']:.3g} particle-steps/s "
          f"({best['wall_s']:.1f} s); ratio ours/LIGGGHTS = {rec['ratio_ours_over_peer']:.2f}")
    if hertz:
        rec["peer"]["packing"] = packing(best["positions"], 0.5 * d)
        rec["packing_difference"] = (rec["packing"]["packing_fraction"]
                                     - rec["peer"]["packing"]["packing_fraction"])
        print(f"  LIGGGHTS  packing fraction {rec['peer']['packing']['packing_fraction']:.4f} "
              f"(bulk {rec['peer']['packing']['bulk_fraction']:.4f}), max speed "
              f"{best['max_speed']:.3g} m/s; ours - LIGGGHTS = {rec['packing_difference']:+.4f}")
    return rec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--peer", choices=["liggghts"], default=None)
    ap.add_argument("--dense-steps", type=int, default=2000)
    ap.add_argument("--settle-time", type=float, default=1.0)
    ap.add_argument("--scenes", nargs="+", choices=SCENES, default=list(SCENES))
    ap.add_argument("--baseline-core", metavar="DIR", default=None,
                    help="directory holding another build's dem_core package: the linear "
                         "scenes are timed with both cores, ratio new/old")
    ap.add_argument("--quick", action="store_true", help="small scenes, for a smoke test")
    ap.add_argument("--out", type=Path, default=None, help="results file (default: "
                    "results/dem_throughput.json, or dem_throughput_quick.json with --quick)")
    args = ap.parse_args()
    scenes = []
    n6, n3 = (2000, 8000) if args.quick else (10374, 83000)
    d6 = 0.006
    x6 = lattice(n6, d6, 1.05 * d6, BOX_HI[1] - 0.5 * d6)
    v6 = np.random.default_rng(2).normal(0.0, 0.01, x6.shape)
    if "settle6" in args.scenes:
        dt6 = LAW.contact_time(0.5 * DENSITY * np.pi / 6 * d6 ** 3) / 20.0
        scenes.append(("settle6", x6, v6, d6, int(round(args.settle_time / dt6)), 1))
    if "dense3" in args.scenes:
        x3, v3 = dense_bed(0.003, n3, settle_s=0.05 if args.quick else 0.15)
        scenes.append(("dense3", x3, v3, 0.003, args.dense_steps, 3))
    if "dense2" in args.scenes and not args.quick:  # its bed takes ~9 min to settle once
        x2, v2 = dense2_bed()
        scenes.append(("dense2", x2, v2, 0.002, args.dense_steps, 1))
    if "settle6_hertz" in args.scenes:
        probe = make_sim(x6[:1], v6[:1], d6, hertz_model(), GLASS["density"])
        probe.step(0)  # the default dt (t_c/20 of the pairs present) is set at the first step
        dt_h = probe.dt
        scenes.append(("settle6_hertz", x6, v6, d6, int(round(args.settle_time / dt_h)), 1))

    results, baseline = [], []
    for name, x, v, d, steps, repeats in scenes:
        results.append(run_scene(name, x, v, d, steps, repeats, args.peer))
        if args.baseline_core and name in LINEAR_SCENES:
            baseline.append(compare_cores(name, x, v, d, steps, repeats, args.baseline_core))
    out_doc = dict(threads=1, results=results,
                   memory=memory_at(20_000 if args.quick else 300_000))
    if "dense3" in args.scenes:
        x3, v3 = dense_bed(0.003, n3, settle_s=0.05 if args.quick else 0.15)
        fc = friction_cost(x3, v3, 0.003, min(args.dense_steps, 1000))
        print(f"friction off: {fc['speedup_without_friction']:.2f}x the throughput of mu = 0.1")
        out_doc["friction_cost"] = fc
    import dem_core

    core_dir = Path(dem_core.__file__).parent
    # a core outside any git tree (installed elsewhere): the repository's commit
    out_doc["core"] = dict(path=str(core_dir), commit=_commit(core_dir) or _commit(HERE))
    if baseline:
        out_doc["baseline_core"] = dict(path=args.baseline_core,
                                        commit=_commit(Path(args.baseline_core)), scenes=baseline)
    out = args.out or HERE / "results" / ("dem_throughput_quick.json" if args.quick
                                          else "dem_throughput.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(out_doc, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
