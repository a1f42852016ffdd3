"""A bed scene decomposed: the spouted bed's quick mode (demos/scenes/spouted_bed.toml:
2,300 beads of 4 mm, a jet through the cone's orifice, 0.2 s coupled) run by `gasgrain run`
serially, on 2 ranks and on 4 (the 4-rank runs share this machine's 2 cores: their
imbalance counts, their time does not), each with the slabs cut once at the settled
bed's quantiles and with `run.rebalance_above` = 1.05 (cut afresh as the load moves).
Every run starts from the same settled bed (settled once, untimed, in the cache).

Recorded per run: the wall time of the command (from its summary: meshing, the fill
from the cache, the coupled run, its files), the imbalance (max / mean particles per
rank) after the settling and at the end, the repartitions, and the core's figures
(the core's rise and the annulus's sinking over the second half); the 2-rank speedup
and parallel efficiency against the serial run of the same call. Results:
benchmarks/results/bed_parallel.json.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SCENE = ROOT / "demos" / "scenes" / "spouted_bed.toml"
MPIEXEC = Path(sys.executable).parent / "mpiexec"


def run(ranks: int, rebalance: float, folder: Path, cache: Path) -> dict:
    cmd = [sys.executable, "-m", "gasgrain.cli", "run", str(SCENE), "--set", "quick=true",
           "--set", f"run.rebalance_above={rebalance}", "-o", str(folder), "--cache",
           str(cache)]
    if ranks > 1:
        cmd = [str(MPIEXEC), "-n", str(ranks)] + cmd
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if done.returncode:
        raise RuntimeError(done.stderr[-2000:])
    s = json.loads((folder / "summary.json").read_text())
    return {"ranks": ranks, "rebalance_above": rebalance, "wall_s": s["wall_s"],
            "imbalance_settled": s["imbalance_settled"], "imbalance_end": s["imbalance"],
            "rebalances": s["rebalances"], "present": s["present"],
            "core_rise_m_s": s["probes"]["spout_rise_m_s"]["mean_second_half"],
            "annulus_rise_m_s": s["probes"]["annulus_rise_m_s"]["mean_second_half"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "results" / "bed_parallel.json")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cache = tmp / "cache"
        run(1, 0.0, tmp / "settle", cache)  # settles the bed once (untimed)
        rows = [run(n, r, tmp / f"n{n}_r{r}", cache)
                for n, r in ((1, 0.0), (2, 0.0), (2, 1.05), (4, 0.0), (4, 1.05))]
    serial = rows[0]["wall_s"]
    for row in rows:
        row["speedup"] = serial / row["wall_s"]
        row["efficiency"] = row["speedup"] / row["ranks"]
        row["cores_shared"] = row["ranks"] > 2
    args.out.write_text(json.dumps({"scene": str(SCENE.relative_to(ROOT)), "quick": True,
                                    "runs": rows}, indent=1))
    for row in rows:
        print(f"n = {row['ranks']}, rebalance_above {row['rebalance_above']:g}: "
              f"{row['wall_s']:.1f} s, speedup {row['speedup']:.2f} (efficiency "
              f"{row['efficiency']:.2f}{', cores shared' if row['cores_shared'] else ''}), "
              f"imbalance {row['imbalance_settled']:.3f} -> {row['imbalance_end']:.3f}, "
              f"{row['rebalances']} cuts; core {row['core_rise_m_s']:+.3f}, annulus "
              f"{row['annulus_rise_m_s']:+.3f} m/s")


if __name__ == "__main__":
    main()
