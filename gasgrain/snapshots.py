"""What a run leaves to look at: ParaView files of the particles (.vtp, listed in a
.pvd) and of the gas (VTX), and a Fig. 6-like cross-section picture (the particles
within one diameter of the mid-plane z = Z/2, shaded by vertical velocity)."""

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


def cross_section(path: Path, x: np.ndarray, r: np.ndarray, v: np.ndarray, size,
                  title: str = "") -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mid = 0.5 * size[2]
    near = np.abs(x[:, 2] - mid) < r
    fig, ax = plt.subplots(figsize=(3.2, 7.5))
    vy = v[near, 1]
    lim = max(float(np.abs(vy).max(initial=0.0)), 1e-6)
    # marker area in points^2 from the radius in data units
    scale = fig.get_size_inches()[1] * 72 / size[1]
    art = ax.scatter(x[near, 0], x[near, 1], s=(2 * r[near] * scale) ** 2 * 0.8, c=vy,
                     cmap="coolwarm", vmin=-lim, vmax=lim, linewidths=0)
    ax.set_xlim(0, size[0])
    ax.set_ylim(0, size[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=8)
    fig.colorbar(art, ax=ax, label="v_y [m/s]", shrink=0.6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_snapshot(folder: Path, sim, gas, size) -> None:
    """Particles (.vtp + .pvd), gas u, p, eps (VTX) and the cross-section PNG; on
    several ranks (collective) the particles are gathered and rank 0 writes them."""
    comm = gas.mesh.comm
    names = ("positions", "velocities", "radii", "gas_force")
    x, v, r, f = (sim.gather(*names) if comm.size > 1
                  else [getattr(sim, name) for name in names])
    if comm.rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
        write_vtp(folder / "particles.vtp", x, {"velocity": v, "radius": r, "gas_force": f})
        write_pvd(folder / "particles.pvd", [(sim.time, "particles.vtp")])
        cross_section(folder / "cross_section.png", x, r, v, size,
                      f"{folder.name}, t = {sim.time:.2f} s")
    comm.Barrier()  # the folder exists before the gas writers open their files in it
    writer = gas.writer(folder / "gas")
    writer.write()
    writer.close()
