"""Tables and figures from runs and sweeps. Every figure function returns the matplotlib Figure
and, given ``out``, writes it as PNG."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import theory  # noqa: E402
from ..core.fields import FLUID  # noqa: E402
from ..reference import load_reference  # noqa: E402
from ..store import open_particles, open_series  # noqa: E402
from .movie import body_window  # noqa: E402
from .sweep import median_by  # noqa: E402


def _save(fig, out):
    if out is not None:
        fig.tight_layout()
        fig.savefig(out, dpi=110)
    return fig


# -- speedup ------------------------------------------------------------------------------
def _against_fewest_threads(frame, by, times, efficiency):
    """Each group of ``by`` (in thread order) with speedup columns ``name = base time / time``
    for every ``name: time column`` of ``times``, the base being the group's run on the fewest
    threads, and ``efficiency = (name, speedup column)``: that speedup x fewest threads /
    threads."""
    import pandas as pd

    out = []
    for _, grp in frame.groupby(list(by), sort=True):
        grp = grp.sort_values("threads", kind="stable")
        base = grp.iloc[0]
        grp = grp.assign(**{name: base[col] / grp[col] for name, col in times.items()})
        name, col = efficiency
        grp = grp.assign(**{name: grp[col] * base["threads"] / grp["threads"]})
        out.append(grp)
    return pd.concat(out, ignore_index=True) if out else frame.iloc[:0]


def speedup(table):
    """Speedup and parallel efficiency against threads, per particle count, from the median
    wall time (time loop only) of the completed jobs."""
    med = median_by(table, ("n_particles", "threads"), "wall_time_s")
    return _against_fewest_threads(med, ["n_particles"], {"speedup": "wall_time_s"},
                                   ("efficiency", "speedup"))


def speedup_figure(table, out=None, cores=None):
    """The seed paper's Fig. 3: speedup (and efficiency) against threads, one curve per size,
    the ideal line and this machine's core count marked."""
    sp = speedup(table)
    cores = cores or os.cpu_count()
    fig, (ax, ae) = plt.subplots(1, 2, figsize=(10, 4))
    tmax = int(sp["threads"].max()) if len(sp) else 1
    ax.plot([1, tmax], [1, tmax], "k--", lw=1, label="ideal")
    for n, grp in sp.groupby("n_particles"):
        ax.plot(grp["threads"], grp["speedup"], "o-", label=f"{int(n)} particles")
        ae.plot(grp["threads"], grp["efficiency"], "o-", label=f"{int(n)} particles")
    _speedup_axes(ax, ae, cores, "speedup (wall time of the time loop)", "parallel efficiency",
                  "Speedup against threads")
    return _save(fig, out)


def _speedup_axes(ax, ae, cores, speedup_label, efficiency_label, title, log2_ticks=None):
    """Labels, grid, legend and the core-count line of a speedup (``ax``) and efficiency
    (``ae``) pair; with ``log2_ticks`` (thread counts), log2 thread axes and speedup axis."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, MaxNLocator, NullLocator

    plain = FuncFormatter(lambda v, _: f"{v:g}")
    for a in (ax, ae):
        a.axvline(cores, color="grey", ls=":", label=f"{cores} cores")
        a.set_xlabel("threads")
        if log2_ticks:
            a.set_xscale("log", base=2)
            a.xaxis.set_major_locator(FixedLocator(log2_ticks))
            a.xaxis.set_major_formatter(plain)
            a.xaxis.set_minor_locator(NullLocator())
        else:
            a.xaxis.set_major_locator(MaxNLocator(integer=True))
        a.grid(alpha=0.3)
        a.legend(fontsize=8 if log2_ticks else None)
    if log2_ticks:
        low, high = ax.get_ylim()
        ax.set_yscale("log", base=2)
        ax.yaxis.set_major_locator(FixedLocator(
            [2.0 ** k for k in range(int(np.floor(np.log2(min(max(low, 1e-3), 1.0)))),
                                     int(np.log2(max(log2_ticks))) + 1)]))
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_locator(NullLocator())
    ax.set_ylabel(speedup_label)
    ae.set_ylabel(efficiency_label)
    ae.set_ylim(0, 1.1)
    ax.set_title(title)
    ae.set_title("Parallel efficiency")


def bench_speedup(table):
    """Speedup of one force evaluation and of one step against threads, per size and strategy,
    from a ``sphflow-bench`` table: medians (``speedup_eval``, ``speedup_step``) and fastest
    repeats (``_min``), each against the same case's run on the fewest threads."""
    cols = ["n_particles", "parallel", "threads", "ms_per_eval", "ms_per_step",
            "ms_per_eval_min", "ms_per_step_min"]
    times = {f"speedup_{k}": f"ms_per_{k}" for k in ("eval", "step", "eval_min", "step_min")}
    return _against_fewest_threads(table[cols], ["n_particles", "parallel"], times,
                                   ("efficiency_eval", "speedup_eval"))


def bench_speedup_figure(table, out=None, cores=None):
    """Speedup of one force evaluation against threads from a ``sphflow-bench`` table: one
    curve per size and strategy (medians, the fastest repeats dotted), the ideal line and the
    core count of the machine that ran it (its ``cores`` column, else this one's)."""
    sp = bench_speedup(table)
    if cores is None and "cores" in table and table["cores"].notna().any():
        cores = int(table["cores"].max())
    cores = cores or os.cpu_count()
    fig, (ax, ae) = plt.subplots(1, 2, figsize=(10, 4))
    tmax = int(sp["threads"].max()) if len(sp) else 1
    ax.plot([1, tmax], [1, tmax], "k--", lw=1, label="ideal")
    for (n, par), grp in sp.groupby(["n_particles", "parallel"], sort=True):
        line, = ax.plot(grp["threads"], grp["speedup_eval"], "o-", label=f"{par}, {int(n)}")
        ax.plot(grp["threads"], grp["speedup_eval_min"], ":", color=line.get_color())
        ae.plot(grp["threads"], grp["efficiency_eval"], "o-", color=line.get_color(),
                label=f"{par}, {int(n)}")
    low = min(sp["speedup_eval"].min(), sp["speedup_eval_min"].min(), 1.0)
    ax.set_ylim(low / 1.1, tmax * 1.1)
    _speedup_axes(ax, ae, cores, "speedup of one force evaluation",
                  "parallel efficiency (medians)",
                  "sphflow-bench: speedup (dotted: fastest repeats)",
                  log2_ticks=sorted({int(t) for t in sp["threads"]}))
    return _save(fig, out)


# -- wedge ---------------------------------------------------------------------------------
def velocity_figure(run_dirs, out=None):
    """The seed paper's Fig. 5: downward velocity (and force) of free-falling wedges against
    momentum theory and, at 25 degrees, the Yettou et al. (2006) experiment; one panel per
    deadrise."""
    runs = []
    for d in run_dirs:
        s = open_series(d)
        if "body_w" in s:
            runs.append(s)
    angles = sorted({float(s.attrs["deadrise"]) for s in runs})
    fig, axes = plt.subplots(2, max(len(angles), 1), figsize=(4.2 * max(len(angles), 1), 7),
                             squeeze=False)
    for col, beta in enumerate(angles):
        ax, af = axes[0, col], axes[1, col]
        first = None
        for s in runs:
            a = s.attrs
            if float(a["deadrise"]) != beta:
                continue
            first = first or a
            t = s.t.values - a["t_contact"]
            lab = f"sphflow {a['n_particles']}" + ("" if a["gravity"] else ", g = 0")
            ax.plot(1e3 * t, -s.body_w.values, label=lab)
            af.plot(1e3 * t, s.body_fz.values / 1e3, label=lab)
        tt = np.linspace(0, float(first["t_end"]) - first["t_contact"], 300)
        for k, name, style in ((theory.VON_KARMAN, "von Karman", "--"),
                               (theory.WAGNER, "Wagner", ":")):
            v, _ = theory.free_fall(tt, beta, first["body_mass"], first["v0"], k,
                                    g=first["gravity"], breadth=first["breadth"])
            ax.plot(1e3 * tt, v, "k" + style, lw=1, label=f"theory, {name}")
            af.plot(1e3 * tt, first["body_mass"] * (np.gradient(-v, tt) + first["gravity"]) / 1e3,
                    "k" + style, lw=1, label=f"theory, {name}")
        if abs(beta - 25.0) < 1e-9:
            ref = load_reference("wedge_yettou2006_25deg_velocity")
            ax.plot(ref["t_ms"], ref["v_down_m_per_s"], "o", mfc="none", color="k", ms=4,
                    label="Yettou et al. 2006")
        ax.set_title(f"deadrise {beta:g} deg")
        ax.set_ylabel("downward velocity (m/s)")
        af.set_ylabel("vertical force (kN/m)")
        af.set_xlabel("time after first contact (ms)")
        for a in (ax, af):
            a.grid(alpha=0.3)
            a.legend(fontsize=7)
    for s in runs:
        s.close()
    return _save(fig, out)


def particles_figure(run_dir, t=0.03, out=None, window=None):
    """The seed paper's Fig. 4: particles at the snapshot nearest time t, coloured by
    pressure (walls and body grey)."""
    with open_particles(run_dir) as p:
        k = int(np.argmin(np.abs(p.time.values - t)))
        x, y, pr = p.x.values[k], p.y.values[k], p.p.values[k]
        kind = p.kind.values
        when = float(p.time.values[k])
        attrs = dict(p.attrs)
    if window is None:  # wedges: the region around the wedge, where it is at this snapshot
        window = body_window(x[None], y[None], kind, attrs)
    if window:
        sel = (x >= window[0]) & (x <= window[1]) & (y >= window[2]) & (y <= window[3])
        x, y, pr, kind = x[sel], y[sel], pr[sel], kind[sel]
    fig, ax = plt.subplots(figsize=(10, 4.6))
    fluid = kind == FLUID
    size = float(np.clip(3e4 / max(len(x), 1), 1.0, 20.0))
    ax.scatter(x[~fluid], y[~fluid], s=size, c="0.55", lw=0, label="walls and body")
    sc = ax.scatter(x[fluid], y[fluid], s=size, c=pr[fluid] / 1e3, cmap="viridis", lw=0,
                    vmin=0, vmax=np.percentile(pr[fluid], 99.5) / 1e3)
    fig.colorbar(sc, ax=ax, label="pressure (kPa)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{attrs.get('scene')} at t = {when:.4g} s ({attrs.get('n_particles')} "
                 f"particles)")
    return _save(fig, out)


# -- work-precision -------------------------------------------------------------------------
PEER_COLUMNS = ("code", "wall_time_s")  # a peer CSV's columns, besides the error's


def error_vs_time(table, error="error_velocity_rms", x="wall_time_s", out=None, peer=None):
    """Error against wall time (log-log) of a sweep, with the observed convergence order in dx
    when dx varies; a sweep over several scenes gets one series and one order per scene.
    ``peer``: a table of another code's points (columns ``code``, ``x`` and ``error``,
    optionally ``n_particles`` and ``status``), drawn beside sphflow's, one marker per code,
    crosses for runs whose status is not ``completed``: the work-precision figure of two
    codes. Returns (figure, order): the order a float (None where dx does not vary), or with
    several scenes a dict of them by scene."""
    ok = table[(table["status"] == "completed") & table[error].notna()] if error in table \
        else table.iloc[0:0]
    fig, ax = plt.subplots(figsize=(6, 4.4))
    scenes = sorted(ok["scene"].dropna().unique()) if "scene" in ok else []
    groups = [(sc, ok[ok["scene"] == sc]) for sc in scenes] if len(scenes) > 1 else [(None, ok)]
    orders = {}
    # label each point by what the sweep varies: particles, sound speed or CFL
    key = next((k for k in ("n_particles", "c0", "cfl") if k in ok and ok[k].nunique() > 1),
               "n_particles")
    unit = {"n_particles": " particles", "c0": " m/s", "cfl": ""}[key]
    prefix = {"cfl": "CFL ", "c0": "c0 = "}.get(key, "")
    for scene, grp in groups:
        if not len(grp):
            continue
        orders[scene] = None
        if grp["dx"].nunique() > 1:
            orders[scene] = float(np.polyfit(np.log(grp["dx"]), np.log(grp[error]), 1)[0])
        label = "sphflow" if peer is not None and scene is None else scene
        if scene is not None and orders[scene] is not None:
            label = f"{scene} (order {orders[scene]:.2f})"
        ax.loglog(grp[x], grp[error], "o", label=label)
        for _, r in grp.drop_duplicates(key).iterrows():  # repeats: one label
            ax.annotate(f"{prefix}{r[key]:g}{unit}", (r[x], r[error]), fontsize=7,
                        textcoords="offset points", xytext=(3, 3))
    order = orders.get(None) if len(groups) == 1 else orders
    if len(groups) == 1 and order is not None:
        ax.set_title(f"{error} against run time (observed order in dx: {order:.2f})")
    else:
        ax.set_title(f"{error} against run time")
    if len(groups) > 1 and peer is None:
        ax.legend(fontsize=8)
    if peer is not None:
        for (code, grp), marker in zip(peer.groupby("code", sort=True), "s^vD"):
            done = grp["status"] == "completed" if "status" in grp else grp[x].notna()
            (line,) = ax.loglog(grp[x][done], grp[error][done], marker, mfc="none",
                                label=str(code))
            if (~done).any():  # runs that stopped early: scored to where they stopped
                ax.loglog(grp[x][~done], grp[error][~done], "x", color=line.get_color(),
                          label=f"{code}, did not complete (scored to where it stopped)")
            if "n_particles" in grp:
                for _, r in grp.drop_duplicates("n_particles").iterrows():
                    ax.annotate(f"{r['n_particles']:g}", (r[x], r[error]), fontsize=7,
                                textcoords="offset points", xytext=(3, -9))
        ax.legend(fontsize=8)
    ax.set_xlabel("wall time of the time loop (s)" if x == "wall_time_s" else x)
    ax.set_ylabel(error)
    ax.grid(alpha=0.3, which="both")
    return _save(fig, out), order


# -- dam break ------------------------------------------------------------------------------
def front_figure(run_dirs, out=None):
    """Surge front Z(T) of dam-break runs against Koshizuka & Oka and Martin & Moyce."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for tag, name, marker in (("Koshizuka & Oka 1996", "dambreak_koshizuka_oka_1996_front", "o"),
                              ("Martin & Moyce 1952",
                               "dambreak_martin_moyce_1952_a1p125in_front", "s")):
        ref = load_reference(name)
        ax.plot(ref["T"], ref["Z"], marker, mfc="none", color="k", label=f"{tag} (experiment)")
    for d in run_dirs:
        with open_series(d) as s:
            if "front_x" not in s:
                continue
            a = s.attrs
            lc = a["column_width"]
            ax.plot(s.t.values * np.sqrt(2 * a["gravity"] / lc), s.front_x.values / lc,
                    label=f"sphflow, {a['n_particles']} particles")
    ax.set_xlabel(r"$T = t\,\sqrt{2g/L}$")
    ax.set_ylabel(r"$Z = x_{front} / L$")
    ax.set_xlim(0, 3.2)
    ax.set_ylim(1, 4.2)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Dam break (column L x 2L): surge front")
    return _save(fig, out)


# -- stability ------------------------------------------------------------------------------
def _reason(message):
    """The first word of the guard criterion (energy, density, NaN, particle, fluid, time)."""
    text = str(message or "")
    return text.split()[0] if text and text != "nan" else ""


def stability_figure(table, out=None):
    """Stability map of a deadrise x impact speed (x CFL) sweep: completed or unstable (with
    the criterion that stopped it), one panel per CFL; and the measured peak pressure of the
    completed runs against Wagner's estimate rho v^2 pi^2 / (8 tan^2 beta)."""
    cfls = sorted(table["cfl"].dropna().unique()) if "cfl" in table else [None]
    fig, axes = plt.subplots(1, len(cfls) + 1, figsize=(4.6 * (len(cfls) + 1), 4.2),
                             squeeze=False)
    for ax, cfl in zip(axes[0], cfls):
        sub = table if cfl is None else table[table["cfl"] == cfl]
        for _, r in sub.iterrows():
            ok = r["status"] == "completed"
            ax.plot(r["deadrise"], r["v0"], "o" if ok else "X", ms=10,
                    color="tab:green" if ok else "tab:red")
            if not ok:
                ax.annotate(_reason(r.get("status_message")), (r["deadrise"], r["v0"]),
                            fontsize=6, xytext=(4, 4), textcoords="offset points")
        ax.set_xlabel("deadrise (deg)")
        ax.set_ylabel("impact speed v0 (m/s)")
        ax.set_title(f"CFL {cfl:g}: green completed, red unstable" if cfl is not None else
                     "green completed, red unstable")
        ax.grid(alpha=0.3)
    ax = axes[0, -1]
    done = table[(table["status"] == "completed") & table["p_max"].notna()]
    if len(done):
        est = [theory.wagner_peak_pressure(v, b) for v, b in zip(done["v0"], done["deadrise"])]
        ax.loglog(est, done["p_max"], "o")
        lim = [min(est + list(done["p_max"])), max(est + list(done["p_max"]))]
        ax.loglog(lim, lim, "k--", lw=1, label="measured = Wagner")
        for e, (_, r) in zip(est, done.iterrows()):
            ax.annotate(f"{r['deadrise']:g} deg, {r['v0']:g} m/s", (e, r["p_max"]), fontsize=6,
                        xytext=(3, 3), textcoords="offset points")
        ax.legend(fontsize=8)
    ax.set_xlabel("Wagner peak pressure estimate (Pa)")
    ax.set_ylabel("largest fluid pressure in the run (Pa)")
    ax.set_title("Peak pressure (completed runs)")
    ax.grid(alpha=0.3, which="both")
    return _save(fig, out)


# -- particle spacing (tensile instability) ----------------------------------------------------
def spacing_figure(histories, out=None):
    """Fraction of clumped fluid particles and the smallest nearest-neighbour distance against
    time, one line per run; ``histories`` maps a label to a ``spacing_history`` table."""
    from .spacing import CLUMPED

    import re

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.8))
    # runs that differ only in the tensile correction share a colour; corrected runs dashed
    pattern = re.compile(r"(^|, )tensile=([^,]+)")
    groups = {}
    for label in histories:
        groups.setdefault(pattern.sub("", label), len(groups))
    cmap = plt.get_cmap("tab10" if len(groups) <= 10 else "tab20")
    for label, h in histories.items():
        m = pattern.search(label)
        corrected = m is not None and float(m.group(2)) > 0.0
        style = dict(color=cmap(groups[pattern.sub("", label)] % cmap.N), marker=".",
                     ls="--" if corrected else "-", label=label)
        a1.plot(h["time"], 100 * h["clumped_fraction"], **style)
        a2.plot(h["time"], h["min_spacing"], **style)
    a1.set_ylabel(f"fluid particles with a neighbour closer than {CLUMPED:g} dx (%)")
    a2.set_ylabel("smallest fluid nearest-neighbour distance (dx)")
    a2.axhline(1.0, color="k", lw=0.8, ls=":")
    for ax in (a1, a2):
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3)
    a1.set_title("Clumping (tensile instability); dashed: tensile correction on")
    a2.set_title("Closest pair")
    if histories:
        a1.legend(fontsize=6, ncol=2 if len(histories) > 8 else 1)
    return _save(fig, out)
