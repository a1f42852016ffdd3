"""The DEM-only silo discharge demo (short version) against Beverloo's law.

References: (1) Beverloo et al. (1961), W = C rho_b sqrt(g) (D_o - k d)^(5/2) with
C = 0.58 and the empirical k range 1.4-2.9 (Nedderman 1992): the measured mass flow
rate must lie in that band, widened by 10 % for C's own scatter (0.55-0.65). The
band is wide (k alone spans a factor 2.7 here); the law fixes the order of magnitude
and the scaling, not the digits. (2) Conservation: every particle is either still in
the silo or left through the orifice (exit radius below D_o / 2). (3) A DEM-only
scene loads nothing of the gas stack (dolfinx, PETSc, fem_gas).
"""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_silo_discharge_follows_beverloo(run_case):
    r = run_case(ROOT / "demos" / "silo_discharge.py", 1, "--quick")
    lo, hi = sorted(r["beverloo_kg_s"])
    print(f"\nrate {r['rate_kg_s'] * 1e3:.1f} g/s, Beverloo {lo * 1e3:.1f}-{hi * 1e3:.1f} g/s")
    assert 0.9 * lo <= r["rate_kg_s"] <= 1.1 * hi
    assert r["discharged"] + r["present"] == r["n"] and r["discharged"] > 0.3 * r["n"]
    assert r["max_exit_radius"] <= 0.5 * r["orifice_diameter"]
    assert not r["gas_modules_loaded"]
