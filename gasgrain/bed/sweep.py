"""A bed scene's sweep: its [sweep] table lists values of scene keys, written as
--set writes them ("boundaries.0.velocity" = [0.8, 1.2]); the runs are every
combination of them, each a bed run in a folder of its own, validated all before any
work. Serially the runs go side by side to a pool of processes (the first run of each
distinct bed first, so that the others start from the bed it settled and kept);
under mpiexec they go one after another, each decomposed over the ranks. The sweep's
folder holds sweep.json (each run's scene as data) and sweep.csv (each run's swept
values and probes); `gasgrain run --resume DIR` runs those without a summary.json.
"""

from __future__ import annotations

import copy
import csv
import itertools
import json
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from gasgrain.bed.model import BedScene
from gasgrain.bed.scene import read_bed_scene
from gasgrain.bed.settled import same_bed
from gasgrain.scene_checks import MAX_RUNS
from gasgrain.scene_schema import SceneError, shown


def _paths(table: dict, prefix: str = "") -> dict[str, object]:
    """{"a": {"b": v}} -> {"a.b": v} (TOML writes dotted keys as nested tables)."""
    out = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_paths(value, path + "."))
        else:
            out[path] = value
    return out


def _label(value) -> str:
    text = f"{value:g}" if isinstance(value, (int, float)) and not isinstance(value, bool) \
        else json.dumps(value, separators=(",", ":")) if not isinstance(value, str) else value
    return "".join(c if c.isalnum() or c in ".-+=" else "-" for c in text)[:40]


@dataclass
class BedSweep:
    name: str
    keys: list[str]
    runs: list[tuple[str, list, BedScene]]  # (folder name, the swept values, its scene)
    raws: list[dict]                        # each run's scene as data (sweep.json)
    base: Path
    study: dict | None = None               # a named study's table (gasgrain.bed.fluidisation)

    @classmethod
    def from_raw(cls, raw: dict, path: Path) -> "BedSweep":
        from gasgrain.scene import set_path

        study = None
        if "study" in raw:
            from gasgrain.bed.fluidisation import as_sweep

            raw, study = as_sweep(raw)
        raw = copy.deepcopy(raw)
        table = raw.pop("sweep")
        if not isinstance(table, dict) or not table:
            raise SceneError("[sweep] lists values of scene keys, e.g. [sweep] "
                             "\"boundaries.0.velocity\" = [0.8, 1.2]")
        swept = _paths(table)
        for key, values in swept.items():
            if not isinstance(values, list) or not values:
                raise SceneError(f"sweep.{key} = {shown(values)}: give a list of the values to "
                                 f"run, e.g. [0.8, 1.2]")
        total = 1
        for values in swept.values():
            total *= len(values)
        if total > MAX_RUNS:
            raise SceneError(f"[sweep]: {total} runs, beyond the {MAX_RUNS} of one sweep")
        # an absolute base, kept in sweep.json: a sweep resumes from any folder
        runs, raws, base = [], [], path.parent.resolve()
        for k, combo in enumerate(itertools.product(*swept.values())):
            one = copy.deepcopy(raw)
            for key, value in zip(swept, combo):
                set_path(one, key.split("."), value, f"sweep.{key}")
            try:
                scene = read_bed_scene(one, base)
            except SceneError as e:
                raise SceneError(f"[sweep] run {k} ({', '.join(f'{a} = {shown(b)}' for a, b in zip(swept, combo))}): {e}") from None
            name = f"{k:03d}_" + "_".join(f"{key.split('.')[-1]}={_label(v)}"
                                          for key, v in zip(swept, combo))
            scene.scene.name = name
            if study is not None and study["sample_after"] >= scene.run.duration:
                raise SceneError(f"study.sample_after = {study['sample_after']:g} s is not "
                                 f"before the runs' end (run.duration = "
                                 f"{scene.run.duration:g} s)")
            runs.append((name, list(combo), scene))
            raws.append(one)
        return cls(raw.get("scene", {}).get("name") or path.stem, list(swept), runs, raws,
                   base, study)

    def write(self, out: Path) -> None:
        (out / "sweep.json").write_text(json.dumps(
            {"name": self.name, "keys": self.keys, "base": str(self.base), "study": self.study,
             "runs": [{"name": n, "values": v, "scene": r}
                      for (n, v, _), r in zip(self.runs, self.raws)]}, indent=1))

    @classmethod
    def read(cls, out: Path) -> "BedSweep":
        data = json.loads((out / "sweep.json").read_text())
        base = Path(data["base"])
        runs = []
        for run in data["runs"]:
            scene = read_bed_scene(run["scene"], base)
            scene.scene.name = run["name"]
            runs.append((run["name"], run["values"], scene))
        return cls(data["name"], data["keys"], runs, [r["scene"] for r in data["runs"]], base,
                   data.get("study"))


def _run_one(scene: BedScene, folder: Path, cache: Path) -> dict:
    from mpi4py import MPI

    from gasgrain.bed.run import BedRun

    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scene.json").write_text(json.dumps(scene.as_dict(), indent=1))
    return BedRun(scene, folder, MPI.COMM_SELF, lambda *a, **k: None, cache=cache).run()


def run_sweep(sweep: BedSweep, out: Path, cache: Path, jobs: int, comm, say) -> list[dict]:
    """Every run of the sweep without a summary.json in `out`; returns all summaries."""
    if comm.rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        sweep.write(out)
    todo = [(n, s) for n, _, s in sweep.runs if not (out / n / "summary.json").is_file()]
    say(f"  {len(sweep.runs)} runs, {len(sweep.runs) - len(todo)} of them done before",
        flush=True)
    if comm.size > 1:
        from gasgrain.bed.run import BedRun

        for k, (name, scene) in enumerate(todo):
            say(f"  run {name} ({k + 1} of {len(todo)})", flush=True)
            BedRun(scene, out / name, comm, say, cache=cache).run()
    elif todo:
        first, rest, seen = [], [], set()
        for name, scene in todo:  # one run per distinct bed settles it first
            (rest if same_bed(scene) in seen else first).append((name, scene))
            seen.add(same_bed(scene))
        with ProcessPoolExecutor(max_workers=min(jobs, len(todo)),
                                 mp_context=mp.get_context("spawn")) as pool:
            for batch in (first, rest):
                futures = [(name, pool.submit(_run_one, scene, out / name, cache))
                           for name, scene in batch]
                for name, f in futures:
                    f.result()
                    say(f"  finished {name}", flush=True)
    comm.Barrier()  # (every run's summary written by its rank 0 before any rank reads)
    summaries = [json.loads((out / n / "summary.json").read_text()) for n, _, _ in sweep.runs]
    if comm.rank == 0:
        _write_csv(out / "sweep.csv", sweep, summaries)
    return summaries


def _write_csv(path: Path, sweep: BedSweep, summaries: list[dict]) -> None:
    probes = list(summaries[0]["probes"]) if summaries else []
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["run", *sweep.keys, "present", *(f"{p} (mean, second half)" for p in probes),
                    *(f"{p} (final)" for p in probes), "wall_s"])
        for (name, values, _), s in zip(sweep.runs, summaries):
            w.writerow([name, *[json.dumps(v) if isinstance(v, list) else v for v in values],
                        s["present"], *(s["probes"][p]["mean_second_half"] for p in probes),
                        *(s["probes"][p]["final"] for p in probes), f"{s['wall_s']:.1f}"])
