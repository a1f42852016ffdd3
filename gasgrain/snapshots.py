"""What a run leaves to look at: ParaView files of the particles (.vtp, listed in a
.pvd), and pictures of the particles within one radius of a vessel's mid-plane, the
settled bed beside the end (Fig. 6-like: shaded by the vertical velocity, or coloured
by species)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def write_vtp(path: Path, x: np.ndarray, point_data: dict[str, np.ndarray]) -> None:
    """Points with data arrays as VTK XML PolyData (ASCII: readable, ~1 MB per 10^4
    particles)."""
    n = len(x)

    def array(name, values):
        values = np.asarray(values, dtype=np.float64).reshape(n, -1)
        body = " ".join(f"{v:.9g}" for v in values.ravel())
        return (f'<DataArray type="Float64" Name="{name}" NumberOfComponents='
                f'"{values.shape[1]}" format="ascii">{body}</DataArray>')

    verts = " ".join(str(i) for i in range(n))
    xml = (
        '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">'
        f'<PolyData><Piece NumberOfPoints="{n}" NumberOfVerts="{n}">'
        f'<Points>{array("points", x)}</Points>'
        f'<Verts><DataArray type="Int64" Name="connectivity" format="ascii">{verts}</DataArray>'
        '<DataArray type="Int64" Name="offsets" format="ascii">'
        f'{" ".join(str(i + 1) for i in range(n))}</DataArray></Verts>'
        '<PointData>' + "".join(array(k, v) for k, v in point_data.items()) + '</PointData>'
        '</Piece></PolyData></VTKFile>\n')
    tmp = path.with_suffix(".tmp")
    tmp.write_text(xml)
    tmp.rename(path)


def write_pvd(path: Path, entries: list[tuple[float, str]]) -> None:
    rows = "".join(f'<DataSet timestep="{t:.9g}" file="{f}"/>' for t, f in entries)
    path.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0">'
                    f'<Collection>{rows}</Collection></VTKFile>\n')


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def section(ax, x, r, colour, lo, hi, axes, cmap, norm) -> None:
    """The particles within one radius of the mid-plane across axes[2] of the box lo..hi,
    drawn to scale on ax (axes[0] across, axes[1] up), coloured by `colour`. Lay out
    the figure (its colour bar too) before: the markers are sized from ax's extent."""
    across, up, depth = axes
    near = np.abs(x[:, depth] - 0.5 * (lo[depth] + hi[depth])) < r
    ax.set_xlim(lo[across], hi[across])
    ax.set_ylim(lo[up], hi[up])
    ax.set_aspect("equal")
    ax.set_xlabel("xyz"[across] + " [m]")
    ax.locator_params(axis="x", nbins=3)
    ax.figure.canvas.draw()
    # marker area in points^2 from the radius in data units
    scale = ax.get_window_extent().height / ax.figure.dpi * 72 / (hi[up] - lo[up])
    ax.scatter(x[near, across], x[near, up], s=(2 * r[near] * scale) ** 2, c=colour[near],
               cmap=cmap, norm=norm, linewidths=0)


def _figure(panels: int, width: float, height: float, cmap, norm, label: str):
    """(figure, its axes, its colour bar) laid out for `section`."""
    import matplotlib.cm

    plt = _pyplot()
    fig, axes = plt.subplots(1, panels, figsize=(width, height), squeeze=False, sharey=True,
                             layout="constrained")
    bar = fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), ax=list(axes[0]),
                       shrink=0.6, label=label)
    return fig, list(axes[0]), bar


def _speed_colours(lim: float):
    import matplotlib.colors

    return "coolwarm", matplotlib.colors.Normalize(-max(lim, 1e-6), max(lim, 1e-6))


def sections_figure(path: Path, frames: list[tuple[str, dict]], lo, hi, axes,
                    species: list[str], title: str) -> None:
    """A bed run's frames side by side (e.g. settled and end): each frame's particles
    (x, r, species, rise: velocity along -gravity) at the vessel's mid-plane, coloured
    by species where there are several, else by their rise velocity."""
    import matplotlib.colors

    across, up, _ = axes
    width = 2.8 * len(frames) * (hi[across] - lo[across]) / (hi[up] - lo[up])
    if len(species) > 1:
        cmap = matplotlib.colors.ListedColormap([f"C{k % 10}" for k in range(len(species))])
        norm = matplotlib.colors.BoundaryNorm(np.arange(len(species) + 1) - 0.5, len(species))
        colour, label = "species", "species"
    else:
        cmap, norm = _speed_colours(max(float(np.abs(f["rise"]).max(initial=0.0))
                                        for _, f in frames))
        colour, label = "rise", "rise velocity [m/s]"
    fig, panels, bar = _figure(len(frames), min(max(width, 2.5), 10) + 1.3, 4.5, cmap, norm,
                               label)
    if len(species) > 1:
        bar.set_ticks(range(len(species)), labels=species)
    panels[0].set_ylabel("xyz"[up] + " [m]")
    fig.suptitle(title, fontsize=9)
    for ax, (name, f) in zip(panels, frames):
        ax.set_title(name, fontsize=8)
        section(ax, f["x"], f["r"], f[colour], lo, hi, axes, cmap, norm)
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
