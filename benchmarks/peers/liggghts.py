"""Run a gasgrain-equivalent DEM scene in LIGGGHTS 3.8.0 as a reference peer.

Contact laws (particle pairs and the six box walls alike), the normal force clamped
at zero (no attraction) in both:
  * run_liggghts: linear spring-dashpot ``hooke/stiffness`` with absolute damping
    coefficients and Coulomb-limited tangential history;
  * run_liggghts_hertz: ``hertz tangential history rolling_friction cdt`` from
    material properties (Young's modulus, Poisson ratio, restitution, friction,
    rolling friction).  LIGGGHTS' hertz damping is the Tsuji form
    C_n = eta sqrt(m* S_n) with eta = -2 sqrt(5/6) ln e / sqrt(ln^2 e + pi^2) (Tsuji,
    Tanaka & Ishida 1992, Powder Technol. 71:239, as written in LIGGGHTS), which with the
    force clamped does not rebound with e; restitution_for_eta() gives the input e
    that makes LIGGGHTS use a chosen eta.

Two LIGGGHTS quirks to keep in mind when comparing trajectories:
  * tangential damping (gamma_t) acts only while a contact sticks, and the
    Coulomb limit caps the spring part alone (|kt*xi| <= mu*Fn);
  * in the setup force pass before step 1 the shear history is not updated, so
    contacts present at t=0 get the undamped-limit force -gamma_t*v_t, even with
    friction 0 (one half-kick; start scenes without overlaps to avoid it).

Run ``python -m benchmarks.peers.liggghts`` for the physics self-check.
"""

import math
import os
import re
import resource
import shutil
import subprocess
import tempfile
import time

import numpy as np

# pair_style and wall/gran take the same model; wall/gran insists on the
# settings coming after the primitive, so they are kept separate.
_MODEL = "model hooke/stiffness tangential history"
# absolute_damping: gamma is used as-is (N*s/m) via the gamman_abs/gammat_abs
# properties, instead of being multiplied by the effective mass.
# limitForce: Fn = max(0, kn*delta - gamma_n*v_n), i.e. no attraction.
_SETTINGS = "absolute_damping on limitForce on"
_HERTZ_MODEL = "model hertz tangential history rolling_friction cdt"
_HERTZ_SETTINGS = "limitForce on"


def _liggghts_binary():
    exe = shutil.which("liggghts")
    if exe:
        return exe
    cmd = ["apt-get", "install", "-y", "liggghts"]
    if os.geteuid() != 0:
        raise RuntimeError("LIGGGHTS not found; install it with: sudo " + " ".join(cmd))
    subprocess.run(cmd, check=True, env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))
    exe = shutil.which("liggghts")
    if not exe:
        raise RuntimeError("'%s' ran but no liggghts binary is on PATH" % " ".join(cmd))
    return exe


def _write_data(path, positions, velocities, radii, density, box_lo, box_hi):
    n = len(radii)
    lines = ["LIGGGHTS data written by gasgrain benchmarks.peers.liggghts", "",
             "%d atoms" % n, "2 atom types", ""]
    for lo, hi, ax in zip(box_lo, box_hi, "xyz"):
        lines.append("%.17g %.17g %slo %shi" % (lo, hi, ax, ax))
    # atom_style granular: id type diameter density x y z
    lines += ["", "Atoms", ""]
    lines += ["%d 1 %.17g %.17g %.17g %.17g %.17g" % (i + 1, 2.0 * radii[i], density, *positions[i])
              for i in range(n)]
    # id vx vy vz wx wy wz (particles start without spin)
    lines += ["", "Velocities", ""]
    lines += ["%d %.17g %.17g %.17g 0 0 0" % (i + 1, *velocities[i]) for i in range(n)]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def _pair_properties(name, pair, wall):
    """A per-type-pair property for type 1 (particles) and type 2 (the walls)."""
    return ("fix m_%s all property/global %s peratomtypepair 2 %.17g %.17g %.17g %.17g"
            % (name, name, pair, wall, wall, wall))


def _hooke_properties(kn, kt, gamma_n, gamma_t, friction, gamma_n_wall, gamma_t_wall):
    # walls are type 2 so that wall contacts (m_eff = m) can get their own absolute damping
    return [_pair_properties(name, pair, wall) for name, pair, wall in (
        ("kn", kn, kn), ("kt", kt, kt), ("gamman_abs", gamma_n, gamma_n_wall),
        ("gammat_abs", gamma_t, gamma_t_wall), ("coefficientFriction", friction, friction))]


def _hertz_properties(youngs_modulus, poisson_ratio, restitution, friction, rolling_friction):
    # the walls (type 2) are made of the particles' material
    lines = ["fix m_%s all property/global %s peratomtype %.17g %.17g" % (name, name, value, value)
             for name, value in (("youngsModulus", youngs_modulus),
                                 ("poissonsRatio", poisson_ratio))]
    return lines + [_pair_properties(name, value, value) for name, value in (
        ("coefficientRestitution", restitution), ("coefficientFriction", friction),
        ("coefficientRollingFriction", rolling_friction))]


def _input_script(data_file, dump_file, box_lo, box_hi, properties, model, settings,
                  dt, steps, skin, gravity):
    lines = [
        "units si",
        "atom_style granular",
        "atom_modify map array",
        "boundary f f f",
        "newton off",  # granular shear history requires newton pair off
        "communicate single vel yes",
        "read_data %s" % data_file,
        "neighbor %.17g bin" % skin,
        "neigh_modify delay 0 every 1 check yes",
    ]
    lines += properties
    lines += ["pair_style gran %s %s" % (model, settings), "pair_coeff * *"]
    for axis, (lo, hi) in zip("xyz", zip(box_lo, box_hi)):
        for side, pos in (("lo", lo), ("hi", hi)):
            lines.append("fix wall_%s%s all wall/gran %s primitive type 2 %splane %.17g %s"
                         % (axis, side, model, axis, pos, settings))
    lines.append("fix integrate all nve/sphere")
    g = math.sqrt(sum(c * c for c in gravity))
    if g > 0.0:
        lines.append("fix gravity all gravity %.17g vector %.17g %.17g %.17g" % (g, *gravity))
    lines += [
        "timestep %.17g" % dt,
        "run %d" % steps,
        # the default %g dump format would keep only 6 significant digits
        "write_dump all custom %s id x y z vx vy vz modify sort id format \"%s\""
        % (dump_file, "%d" + " %.17g" * 6),
    ]
    return "\n".join(lines) + "\n"


def _read_dump(path, n):
    with open(path) as f:
        text = f.read()
    body = text.split("ITEM: ATOMS", 1)[1].split("\n", 1)[1]
    table = np.loadtxt(body.splitlines(), ndmin=2)
    if table.shape[0] != n:
        raise RuntimeError("LIGGGHTS dump has %d atoms, expected %d (atoms lost?)" % (table.shape[0], n))
    order = table[:, 0].astype(int) - 1
    pos = np.empty((n, 3))
    vel = np.empty((n, 3))
    pos[order] = table[:, 1:4]
    vel[order] = table[:, 4:7]
    return pos, vel


def run_liggghts(positions, velocities, radii, density, box_lo, box_hi, kn, kt, gamma_n, gamma_t, friction,
                 dt, steps, skin, gravity=(0.0, -9.81, 0.0), workdir=None, threads=1,
                 gamma_n_wall=None, gamma_t_wall=None) -> dict:
    """Run the scene in LIGGGHTS with the linear law and return timings and the final state.

    gamma_n_wall, gamma_t_wall: damping of particle-wall contacts (default: as pairs).

    LIGGGHTS-PUBLIC has no OpenMP styles, so ``threads > 1`` runs that many MPI
    ranks through mpirun. peak_rss_mb is the largest single child process seen
    by this Python process so far (one rank under mpirun), not a sum.
    """
    properties = _hooke_properties(kn, kt, gamma_n, gamma_t, friction,
                                   gamma_n if gamma_n_wall is None else gamma_n_wall,
                                   gamma_t if gamma_t_wall is None else gamma_t_wall)
    return _run(positions, velocities, radii, density, box_lo, box_hi, properties, _MODEL,
                _SETTINGS, dt, steps, skin, gravity, workdir, threads)


def run_liggghts_hertz(positions, velocities, radii, density, box_lo, box_hi, youngs_modulus,
                       poisson_ratio, restitution, friction, rolling_friction, dt, steps, skin,
                       gravity=(0.0, -9.81, 0.0), workdir=None, threads=1) -> dict:
    """As run_liggghts, with Hertz-Mindlin and constant directional rolling torque (cdt).

    One material for particles and walls. ``restitution`` is LIGGGHTS' input e, which
    sets eta (see the module docstring), not the rebound it realises.
    """
    properties = _hertz_properties(youngs_modulus, poisson_ratio, restitution, friction,
                                   rolling_friction)
    return _run(positions, velocities, radii, density, box_lo, box_hi, properties,
                _HERTZ_MODEL, _HERTZ_SETTINGS, dt, steps, skin, gravity, workdir, threads)


def _run(positions, velocities, radii, density, box_lo, box_hi, properties, model, settings,
         dt, steps, skin, gravity, workdir, threads) -> dict:
    exe = _liggghts_binary()
    positions = np.asarray(positions, dtype=float).reshape(-1, 3)
    velocities = np.asarray(velocities, dtype=float).reshape(-1, 3)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    n = len(radii)
    workdir = workdir or tempfile.mkdtemp(prefix="liggghts_")
    os.makedirs(workdir, exist_ok=True)
    data_file = os.path.join(workdir, "data.liggghts")
    dump_file = os.path.join(workdir, "final.dump")
    script = os.path.join(workdir, "in.liggghts")
    log_file = os.path.join(workdir, "log.liggghts")
    if os.path.exists(dump_file):
        os.remove(dump_file)  # never mistake a previous run's state for this one's

    _write_data(data_file, positions, velocities, radii, density, box_lo, box_hi)
    with open(script, "w") as f:
        f.write(_input_script(data_file, dump_file, box_lo, box_hi, properties, model, settings,
                              dt, steps, skin, gravity))

    cmd = [exe, "-in", script, "-log", log_file, "-echo", "none", "-screen", "none", "-nocite"]
    if threads > 1:
        mpi = ["mpirun", "-np", str(threads)]
        if os.geteuid() == 0:
            mpi.append("--allow-run-as-root")
        cmd = mpi + cmd
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    total_wall = time.perf_counter() - t0
    peak_rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0

    log = open(log_file).read() if os.path.exists(log_file) else ""
    if proc.returncode != 0 or "ERROR" in log:
        tail = "\n".join((log + proc.stdout + proc.stderr).strip().splitlines()[-20:])
        raise RuntimeError("LIGGGHTS failed (rc=%d), see %s:\n%s" % (proc.returncode, log_file, tail))
    loop = re.search(r"Loop time of (\S+) on (\d+) procs for (\d+) steps", log)
    version = re.search(r"LIGGGHTS \(Version ([^,)]+)", log)
    if not loop:
        raise RuntimeError("no 'Loop time' line in %s" % log_file)
    pos, vel = _read_dump(dump_file, n)
    return dict(loop_wall_s=float(loop.group(1)), total_wall_s=total_wall, positions=pos,
                velocities=vel, steps=int(loop.group(3)), n=n, peak_rss_mb=peak_rss_mb,
                version=version.group(1) if version else "unknown", input_script=script)


def restitution(kn, meff, gamma_n, clamped=True):
    """Analytic normal restitution of a linear spring-dashpot contact.

    With the force clamped at zero the contact ends when kn*delta + gamma*v_n
    reaches zero, earlier than delta = 0; the velocity there is exactly
    v0*exp(-b*tc). Unclamped, the contact lasts half a damped period.
    """
    b = gamma_n / (2.0 * meff)
    omega = math.sqrt(kn / meff - b * b)
    if clamped:
        tc = (math.pi - math.atan2(2.0 * b * omega, omega * omega - b * b)) / omega
    else:
        tc = math.pi / omega
    return math.exp(-b * tc)


def _gamma_for(e_target, kn, meff):
    """Clamped-model gamma_n giving e_target, by bisection (e falls with gamma)."""
    lo, hi = 0.0, 2.0 * math.sqrt(kn * meff) * (1.0 - 1e-12)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if restitution(kn, meff, mid) > e_target else (lo, mid)
    return 0.5 * (lo + hi)


def hertz_restitution(eta):
    """Rebound e of the clamped Hertz law with the Tsuji damping C_n = eta sqrt(m* S_n):
    gasgrain's integration of the scaled impact (dem_core/src/contact_damping.cpp; e
    depends on eta alone, not on the impact speed)."""
    from dem_core import _core

    return _core.hertz_impact(eta)[0]


def eta_for_restitution(e):
    """eta of the Tsuji-form Hertz damping whose clamped law rebounds with e: the one
    gasgrain uses."""
    from dem_core import _core

    return _core.hertz_damping_for_restitution(e)


def liggghts_eta(e):
    """eta that LIGGGHTS' hertz model uses for input restitution e."""
    log_e = math.log(e)
    return -2.0 * math.sqrt(5.0 / 6.0) * log_e / math.sqrt(log_e * log_e + math.pi * math.pi)


def restitution_for_eta(eta):
    """LIGGGHTS input restitution e that makes its hertz model use this eta
    (liggghts_eta inverted: beta = -eta / (2 sqrt(5/6)), ln e = pi beta / sqrt(1 - beta^2))."""
    beta = -eta / (2.0 * math.sqrt(5.0 / 6.0))
    return math.exp(math.pi * beta / math.sqrt(1.0 - beta * beta))


def _mass(radius, density):
    return density * 4.0 / 3.0 * math.pi * radius ** 3


def _steps(gap, v, kn, meff, dt):
    """Steps to close the gap and finish the contact (which lasts < pi/omega0)."""
    return int(math.ceil((gap / v + 1.5 * math.pi * math.sqrt(meff / kn)) / dt))


def _drop(radius, density, kn, gamma_n, dt, workdir, v0=1.0, gap=1e-4, g=9.81):
    """Sphere hitting the floor; returns measured e = v_lift-off / v_touch-down.

    Free flight conserves v^2/2 + g*y, which maps the start and end states to
    the velocities at touch-down and lift-off (centre at y = radius).
    """
    y0 = radius + gap
    steps = _steps(gap, v0, kn, _mass(radius, density), dt)
    out = run_liggghts([[0.01, y0, 0.01]], [[0.0, -v0, 0.0]], [radius], density,
                       (0.0, 0.0, 0.0), (0.02, 0.02, 0.02), kn, kn, gamma_n, gamma_n, 0.0,
                       dt, steps, 0.1 * radius, gravity=(0.0, -g, 0.0), workdir=workdir)
    return _rebound(out, radius, y0, v0, g, steps)


def _rebound(out, radius, y0, v0, g, steps):
    y1, vy1 = out["positions"][0, 1], out["velocities"][0, 1]
    if vy1 <= 0.0 or y1 <= radius:
        raise RuntimeError("sphere has not left the floor after %d steps" % steps)
    v_down = math.sqrt(v0 * v0 + 2.0 * g * (y0 - radius))
    v_up = math.sqrt(vy1 * vy1 + 2.0 * g * (y1 - radius))
    return v_up / v_down


def _drop_hertz(e_input, workdir, radius=3e-3, density=2500.0, youngs=5e6, poisson=0.3,
                v0=1.0, gap=1e-4, g=0.0):
    """Sphere hitting the floor with the hertz model (floor of the same material);
    returns the measured e = v_lift-off / v_touch-down. Without gravity by default:
    g t_c / v0 ~ 1e-2 here, which shifts the nonlinear law's rebound by ~0.5 %."""
    m = _mass(radius, density)
    e_star = youngs / (2.0 * (1.0 - poisson ** 2))  # sphere and floor of one material
    # Hertz contact duration at impact speed v0 (Johnson 1985, Contact Mechanics, eq. 11.24)
    t_c = 2.87 * (m * m / (radius * e_star ** 2 * v0)) ** 0.2
    dt = t_c / 200.0
    steps = int(math.ceil((gap / v0 + 1.5 * t_c) / dt))
    y0 = radius + gap
    out = run_liggghts_hertz([[0.01, y0, 0.01]], [[0.0, -v0, 0.0]], [radius], density,
                             (0.0, 0.0, 0.0), (0.02, 0.02, 0.02), youngs, poisson, e_input,
                             0.0, 0.0, dt, steps, 0.1 * radius, gravity=(0.0, -g, 0.0),
                             workdir=workdir)
    return _rebound(out, radius, y0, v0, g, steps)


def _head_on(radius, density, kn, gamma_n, dt, workdir, v=0.5, gap=1e-4):
    """Two equal spheres colliding along x without gravity; returns measured e."""
    steps = _steps(gap, 2.0 * v, kn, 0.5 * _mass(radius, density), dt)
    pos = [[0.01 - radius - gap / 2, 0.01, 0.01], [0.01 + radius + gap / 2, 0.01, 0.01]]
    out = run_liggghts(pos, [[v, 0.0, 0.0], [-v, 0.0, 0.0]], [radius, radius], density,
                       (0.0, 0.0, 0.0), (0.02, 0.02, 0.02), kn, kn, gamma_n, gamma_n, 0.0,
                       dt, steps, 0.1 * radius, gravity=(0.0, 0.0, 0.0), workdir=workdir)
    vx = out["velocities"][:, 0]
    return (vx[1] - vx[0]) / (2.0 * v)


def selfcheck():
    """Restitution of wall and pair contacts against the analytic predictions.

    The same gamma_n is used at two densities: only absolute damping makes e
    follow the mass-dependent clamped prediction; LIGGGHTS' default would
    multiply gamma_n by the effective mass ("m-scaled" column).
    """
    radius, kn, e_target, dt = 3e-3, 1e4, 0.7, 2e-7
    gamma_n = _gamma_for(e_target, kn, _mass(radius, 1000.0))
    print("LIGGGHTS self-check: radius %g m, kn %g N/m, dt %g s, friction 0" % (radius, kn, dt))
    print("gamma_n = %.6g N*s/m (clamped-model value for e = %.2f at density 1000)" % (gamma_n, e_target))
    print("%-32s %9s %9s %9s %9s" % ("case", "measured", "clamped", "unclamp", "m-scaled"))
    cases = [("sphere-floor drop, rho=1000", _drop, 1000.0, 1.0),
             ("sphere-floor drop, rho=8000", _drop, 8000.0, 1.0),
             ("sphere-sphere head-on, rho=1000", _head_on, 1000.0, 0.5)]
    ok = True
    with tempfile.TemporaryDirectory(prefix="liggghts_check_") as workdir:
        for label, scene, rho, meff_factor in cases:
            meff = meff_factor * _mass(radius, rho)
            e = scene(radius, rho, kn, gamma_n, dt, workdir)
            e_clamped = restitution(kn, meff, gamma_n)
            print("%-32s %9.5f %9.5f %9.5f %9.5f" % (label, e, e_clamped,
                                                     restitution(kn, meff, gamma_n, clamped=False),
                                                     restitution(kn, meff, gamma_n * meff)))
            ok &= abs(e - e_clamped) < 2e-3 * e_clamped
    print("PASS: matches the clamped, absolute-damping prediction" if ok else "FAIL")
    # hertz: input e sets eta = liggghts_eta(e); the clamped law then rebounds with
    # hertz_restitution(eta), which is not e
    e_target = 0.5
    hertz_ok = True
    print("hertz drop, radius 3 mm, E 5e6 Pa, nu 0.3, v0 1 m/s, friction 0")
    print("%-32s %9s %9s %9s" % ("LIGGGHTS input e", "eta", "measured", "predicted"))
    with tempfile.TemporaryDirectory(prefix="liggghts_check_") as workdir:
        for e_input in (e_target, restitution_for_eta(eta_for_restitution(e_target))):
            eta = liggghts_eta(e_input)
            e, e_pred = _drop_hertz(e_input, workdir), hertz_restitution(eta)
            print("%-32.6f %9.5f %9.5f %9.5f" % (e_input, eta, e, e_pred))
            # the time-stepping error is first order in dt: measured -0.13 % at t_c/200,
            # -0.02 % at t_c/800
            hertz_ok &= abs(e - e_pred) < 2e-3 * e_pred
    print("PASS: hertz rebound matches the clamped Tsuji-form prediction" if hertz_ok else "FAIL")
    return ok and hertz_ok


if __name__ == "__main__":
    raise SystemExit(0 if selfcheck() else 1)
