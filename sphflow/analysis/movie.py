"""An animation of a run's particle snapshots coloured by pressure, with the walls and the body
drawn (``sphflow-analyze movie``): GIF through Pillow (a matplotlib dependency) or MP4 through
ffmpeg, matplotlib's animation writers. There is one frame per snapshot of ``particles.nc``:
for a smooth entry, run with a short ``output.dt`` (e.g. ``output.dt=0.001``). A run with a
body is drawn zoomed on it (``whole=True``: the whole tank)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402

from ..store import open_particles, open_series  # noqa: E402

FORMATS = ("gif", "mp4")


def pressure_scale(attrs, p):
    """The colour scale's top, Pa: rho0 v0^2 for a scene with an impact speed, else the 99th
    percentile of the fluid's pressure over the run."""
    if "v0" in attrs:
        return attrs["rho0"] * attrs["v0"] ** 2
    top = float(np.nanpercentile(p, 99)) if np.isfinite(p).any() else 1.0
    return top if top > 0 else 1.0


def body_window(x, y, kind, attrs):
    """(x0, x1, y0, y1) around the body over every frame: 0.8 breadths either side of its
    centre, from 0.45 breadths below the lowest of the keel and the calm surface to 0.3 above
    the highest of the body and the surface; None for a run without a body."""
    body = kind == 2
    if not body.any() or "breadth" not in attrs:
        return None
    b, surf = attrs["breadth"], attrs["water_depth"]
    xc = float(x[0][body].mean())
    low, high = float(y[:, body].min()), float(y[:, body].max())
    return xc - 0.8 * b, xc + 0.8 * b, min(surf, low) - 0.45 * b, max(surf, high) + 0.3 * b


def write_movie(run_dir, fmt="gif", fps=10, out=None, whole=False):
    """Write ``<run_dir>/movie.<fmt>`` (or ``out``); returns its path. Fluid particles are
    coloured by pressure from 0 to ``pressure_scale``, walls grey, the body black; zoomed on
    the body (``body_window``) unless ``whole``. Raises RuntimeError when the format's writer
    is missing (mp4 needs ffmpeg)."""
    if fmt not in FORMATS:
        raise ValueError(f"format {fmt!r}: one of {', '.join(FORMATS)}")
    writer = animation.PillowWriter(fps=fps) if fmt == "gif" else None
    if fmt == "mp4":
        if not animation.FFMpegWriter.isAvailable():
            raise RuntimeError("mp4 needs ffmpeg on the PATH (or use --format gif)")
        writer = animation.FFMpegWriter(fps=fps)
    run_dir = Path(run_dir)
    out = Path(out) if out else run_dir / f"movie.{fmt}"
    with open_series(run_dir) as s:
        attrs = dict(s.attrs)
    with open_particles(run_dir) as d:
        times, kind = d.time.values, d.kind.values
        x, y, p = d.x.values, d.y.values, d.p.values
    fluid = kind == 0
    top = pressure_scale(attrs, p[:, fluid])
    fig, ax = plt.subplots(figsize=(8, 4.6))
    window = None if whole else body_window(x, y, kind, attrs)
    shown = kind.size
    if window is not None:
        ax.set_xlim(window[0], window[1])
        ax.set_ylim(window[2], window[3])
        inside = ((x[0] >= window[0]) & (x[0] <= window[1]) & (y[0] >= window[2]) &
                  (y[0] <= window[3]))
        shown = max(int(inside.sum()), 1)
    size = max(0.2, min(12.0, 2.0e4 / shown))
    ax.scatter(x[0][kind == 1], y[0][kind == 1], s=size, c="0.6", lw=0)  # the tank's walls
    body = ax.scatter(x[0][kind == 2], y[0][kind == 2], s=size, c="k", lw=0)
    dots = ax.scatter(x[0][fluid], y[0][fluid], s=size, c=p[0][fluid], cmap="viridis",
                      vmin=0.0, vmax=top, lw=0)
    bar = fig.colorbar(dots, ax=ax, shrink=0.8)
    bar.set_label("p, Pa" + (" (top: rho0 v0^2)" if "v0" in attrs else ""))
    ax.set_aspect("equal")
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    title = ax.set_title("")
    label = f"{attrs.get('scene', '')}, {attrs.get('n_particles', kind.size):,} particles"

    # each frame drawn once, by the writer's grab (FuncAnimation.save draws every frame twice:
    # once for the screen it does not have here, once for the file)
    with writer.saving(fig, out, dpi=90):
        for k in range(len(times)):
            dots.set_offsets(np.c_[x[k][fluid], y[k][fluid]])
            dots.set_array(p[k][fluid])
            body.set_offsets(np.c_[x[k][kind == 2], y[k][kind == 2]])
            title.set_text(f"{label}: t = {times[k] * 1e3:.1f} ms")
            writer.grab_frame()
    plt.close(fig)
    return out
