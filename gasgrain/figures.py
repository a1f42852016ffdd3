"""The paper's Figs. 3-5 and 7-9: bed pressure gradient against inflow velocity, with
Ergun's curve (Eq. 33, void fraction form) and the lift-off line (Eq. 34)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gasgrain.correlations import ergun_gradient


def gradient_figure(path: Path, row: dict, rho_g: float, eta: float, title: str = "") -> None:
    """A case's gradients against inflow (gasgrain.analysis.analyse_case's row; the
    in-bed slope where the row has it), with Ergun's curve and the lift-off line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    u = np.array(row["inflow"])
    held = np.array([r.startswith("held") for r in row["regime"]], dtype=bool)
    mean, std = np.array(row["gradient_mean"]), np.array(row["gradient_std"])
    ax.errorbar(u[~held], mean[~held], yerr=std[~held], fmt="o", capsize=3,
                label="bed pressure drop / settled height (mean, 1 std)")
    if held.any():
        ax.errorbar(u[held], mean[held], yerr=std[held], fmt="o", mfc="none", color="C3",
                    capsize=3, label="same, bed held by the walls (not in the plateau)")
    if "band_gradient_mean" in row:
        ax.errorbar(u + 0.02, row["band_gradient_mean"], yerr=row["band_gradient_std"],
                    fmt="s", mfc="none", capsize=3, label="in-bed slope")
    grid = np.linspace(0.0, max(u.max(), row["liftoff_ergun_eq34"]) * 1.05, 200)
    ax.plot(grid, [ergun_gradient(row["void"], x, row["fine_diameter"], rho_g, eta)
                   for x in grid], "k--", label="Ergun (Eq. 33)")
    ax.axhline(row["liftoff_gradient"], color="k", ls=":", label="lift-off (Eq. 34)")
    if row["liftoff_measured"] is not None:
        ax.axvline(row["liftoff_measured"], color="C3", lw=0.8,
                   label=f"measured lift-off {row['liftoff_measured']:.2f} m/s")
    top = max(np.add(row["gradient_mean"], row["gradient_std"]).max(), row["liftoff_gradient"])
    ax.set_ylim(0, 1.15 * top)
    ax.set_xlabel("inflow velocity [m/s]")
    ax.set_ylabel("pressure gradient less rho_g g [Pa/m]")
    title = title or (f"d_f = {row['fine_diameter'] * 1e3:g} mm in d_c = "
                      f"{row['diameter'] * 1e3:g} mm (s = {row['scale']:g})"
                      if row["scale"] > 1 + 1e-12 else f"resolved d = {row['diameter'] * 1e3:g} mm")
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def series_figure(path: Path, names: list[str], rows: list[list[float]], title: str) -> None:
    """A run's probes against time, one panel each (probes.png beside probes.csv)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = np.array(rows, float).reshape(len(rows), len(names))
    panels = len(names) - 1
    fig, axes = plt.subplots(panels, 1, figsize=(6, 1.9 * panels + 0.6), sharex=True,
                             squeeze=False)
    for k, ax in enumerate(axes[:, 0], start=1):
        ax.plot(data[:, 0], data[:, k], lw=1.2)
        ax.set_ylabel(names[k], fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time of the run [s]")
    axes[0, 0].set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
