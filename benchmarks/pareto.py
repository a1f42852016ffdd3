"""Pareto fronts of (run time, error) points: the front, its plot, and the cheapest
setting that meets an accuracy target."""

from __future__ import annotations

from pathlib import Path


def front(points: list[dict], error: str) -> list[dict]:
    """Points not beaten on both cost and |error| (those with an error), by cost."""
    valid = sorted((p for p in points if p.get(error) is not None),
                   key=lambda p: (p["seconds"], abs(p[error])))
    out, best = [], float("inf")
    for p in valid:
        if abs(p[error]) < best:
            out.append(p)
            best = abs(p[error])
    return out


def cheapest(points: list[dict], error: str, target: float) -> dict | None:
    """The cheapest point whose |error| is within `target` (None: no point meets it)."""
    ok = [p for p in points if p.get(error) is not None and abs(p[error]) <= target]
    return min(ok, key=lambda p: p["seconds"]) if ok else None


def plot(path: Path, points: list[dict], error: str, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    valid = [p for p in points if p.get(error) is not None]
    if not valid:
        return
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for group in sorted({p["sweep"] for p in valid}):
        pts = [p for p in valid if p["sweep"] == group]
        ax.scatter([p["seconds"] for p in pts], [max(abs(p[error]), 1e-6) for p in pts],
                   label=group, s=24)
    f = front(points, error)
    ax.step([p["seconds"] for p in f], [max(abs(p[error]), 1e-6) for p in f], "k--",
            where="post", lw=0.8, label="Pareto front")
    for p in f:
        ax.annotate(p["label"], (p["seconds"], max(abs(p[error]), 1e-6)), fontsize=6,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time [s, one core]")
    ax.set_ylabel(f"|{error}|")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
