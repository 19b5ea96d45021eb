"""One figure per validation case, by the name its ``case.yaml`` gives (``figure:``). The
velocity, pressure, gauge and front figures are ``sphflow-analyze``'s; the force, hydrostatic and
determinism ones are drawn here."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import theory  # noqa: E402
from ..analysis.figures import front_figure, velocity_figure  # noqa: E402
from ..analysis.pressure import pressure_figure  # noqa: E402
from ..core.fields import FLUID  # noqa: E402
from ..store import open_particles, open_series  # noqa: E402


def _done(fig, out):
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def force_figure(run_dirs, out):
    """A forced entry's vertical force against momentum theory's band (von Karman to
    Wagner) until the chines wet."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for d in run_dirs:
        with open_series(d) as s:
            a = dict(s.attrs)
            t = s.t.values - a["t_contact"]
            ax.plot(1e3 * t, s.body_fz.values / 1e3, label=f"sphflow, {a['n_particles']:,} "
                    "particles")
    tt = np.linspace(0.0, float(t.max()), 300)
    for k, name, style in ((theory.VON_KARMAN, "von Karman", "--"),
                           (theory.WAGNER, "Wagner", ":")):
        force = theory.forced_force(tt, a["deadrise"], a["v0"], k, a["rho0"])
        ax.plot(1e3 * tt, force / 1e3, "k" + style, lw=1, label=f"theory, {name}")
    wet = theory.chine_wetting_depth(a["breadth"], a["deadrise"], theory.WAGNER) / a["v0"]
    ax.axvline(1e3 * 0.5 * wet, color="0.6", lw=0.8, label="end of the scored window")
    ax.set_xlabel("time after first contact (ms)")
    ax.set_ylabel("vertical force (kN/m)")
    ax.set_title(f"forced entry at {a['v0']:g} m/s, deadrise {a['deadrise']:g} deg")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    _done(fig, out)


def hydrostatic_figure(run_dirs, out):
    """The fluid's pressure against height at the last snapshot, beside rho0 g (H - y)."""
    fig, ax = plt.subplots(figsize=(5.2, 4.6))
    for d in run_dirs:
        with open_particles(d) as p:
            a = dict(p.attrs)
            fluid = p.kind.values == FLUID
            y, pr = p.y.values[-1][fluid], p.p.values[-1][fluid]
            when = float(p.time.values[-1])
        ax.plot(pr / 1e3, y, ".", ms=2, alpha=0.5,
                label=f"sphflow at t = {when:g} s, {a['n_particles']:,} particles")
    top = float(a.get("water_depth", y.max()))  # the laid-out surface, H
    depth = np.linspace(0.0, top, 50)
    ax.plot(a["rho0"] * a["gravity"] * (top - depth) / 1e3, depth, "k-", lw=1,
            label=f"rho0 g (H - y), H = {top:.3f} m")
    ax.set_xlabel("pressure (kPa)")
    ax.set_ylabel("height y (m)")
    ax.set_title("water at rest")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    _done(fig, out)


def determinism_figure(run_dirs, out):
    """The body's vertical velocity (or the largest pressure) of runs on different thread
    counts, and each one's difference from the first run's."""
    fig, (ax, ad) = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    base = None
    for d in run_dirs:
        with open_series(d) as s:
            name = "body_w" if "body_w" in s else "p_max"
            t, v = s.t.values, s[name].values
            threads = s.attrs["threads"]
        ax.plot(1e3 * t, v, lw=1.5 if base is None else 0.8,
                ls="-" if base is None else "--", label=f"{threads} thread(s)")
        if base is None:
            base = (t, v)
            continue
        same = t.shape == base[0].shape
        diff = np.abs(v - base[1]) if same else np.full(t.shape, np.nan)
        ad.plot(1e3 * t, diff, label=f"{threads} threads: largest |difference| "
                f"{np.nanmax(diff) if same else float('nan'):g}")
    ax.set_ylabel(name)
    ax.set_title("the same run on different thread counts")
    ax.legend(fontsize=8)
    ad.set_ylabel(f"|{name} - one thread's|")
    ad.set_xlabel("time (ms)")
    ad.legend(fontsize=8)
    for a in (ax, ad):
        a.grid(alpha=0.3)
    _done(fig, out)


def _pressure(run_dirs, out):
    pressure_figure(run_dirs, out)


def _velocity(run_dirs, out):
    plt.close(velocity_figure(run_dirs, out))


def _front(run_dirs, out):
    plt.close(front_figure(run_dirs, out))


DRAW = {"velocity": _velocity, "force": force_figure, "pressure": _pressure,
        "gauges": _pressure, "front": _front, "hydrostatic": hydrostatic_figure,
        "determinism": determinism_figure}


def draw(figure, run_dirs, out):
    """Draw the case's ``figure`` of ``run_dirs`` into ``out`` (PNG)."""
    DRAW[figure](run_dirs, out)
