"""Slamming pressure from stored runs: the wedge's pressure in similarity variables and the gauge
histories (``sphflow-analyze pressure``)."""

import math
from collections import namedtuple
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

from .. import theory  # noqa: E402
from ..scenes.wedge import both_sides  # noqa: E402
from ..store import SURFACE_FILE, open_series, open_surface  # noqa: E402


def run_scene(run_dir):
    """The scene object of a stored run, rebuilt from its config (the ``config`` attribute)."""
    from ..scenes import make_scene

    with open_series(run_dir) as s:
        config = yaml.safe_load(s.attrs["config"])["scene"]
    params = {k: v for k, v in config.items() if k not in ("name", "_target_")}
    return make_scene(config["_target_"], params)


def surface_columns(run_dir):
    with open_surface(run_dir) as d:
        return {name: d[name].values for name in ("time", "s", "side", "p", "z")}, dict(d.attrs)


def wedge_pressure(run_dir):
    """(scores, profiles) of a forced wedge entry: the attributes ``Wedge.pressure_scores``
    gives, and the similarity window's side-averaged profiles (t after contact, Cp, eta =
    z / (V t); ``Wedge.similarity_profiles``)."""
    scene = run_scene(run_dir)
    surface, attrs = surface_columns(run_dir)
    with open_series(run_dir) as s:
        series = {"t": s.t.values, "body_fz": s.body_fz.values}
    profiles = scene.similarity_profiles(surface, attrs["rho0"], attrs["dx"])
    return scene.pressure_scores(profiles, series, attrs["rho0"]), profiles


def free_fall_profiles(run_dir):
    """A free fall's side-averaged profiles in the variables of a constant-speed entry, taken
    with the wedge's own motion at each record: (t after contact, Cp = p / (0.5 rho0 V^2),
    eta = z / zeta), V the downward speed and zeta the keel's depth below the calm surface
    (V t for a constant speed; with V t, V the slowed speed of the record, the spray root of a
    decelerating wedge would sit far above Wagner's). The records from when the keel is three
    particle spacings deep (earlier profiles are smeared over the kernel's support) to 80% of
    Wagner's chine-wetting time at v0. A free fall has no similarity window (its speed
    changes), so these are drawn, not scored."""
    scene = run_scene(run_dir)
    surface, attrs = surface_columns(run_dir)
    with open_series(run_dir) as s:
        t_series, down, keel = s.t.values - scene.t_contact, -s.body_w.values, s.body_z.values
    tau = np.asarray(surface["time"]) - scene.t_contact
    t_chine = theory.chine_wetting_depth(scene.breadth, scene.deadrise, theory.WAGNER) / scene.v0
    depth = -np.interp(tau, t_series, keel)
    rows = np.flatnonzero((depth >= 3.0 * attrs["dx"]) & (tau <= 0.8 * t_chine))
    speed = np.interp(tau[rows], t_series, down)
    p, z = both_sides(surface, rows)
    rho0 = attrs["rho0"]
    return tau[rows], p / (0.5 * rho0 * speed[:, None] ** 2), z / depth[rows][:, None]


def ensemble_key(config_yaml):
    """What a run of a lattice-phase ensemble shares with the others: its physics config
    (``config.physics_config``) without the keel's drop height, which only moves the body's
    particle lattice against the fluid's (and the time of contact), and without the output
    keys."""
    from omegaconf import OmegaConf

    from ..config import physics_config

    cfg = physics_config(OmegaConf.create(config_yaml))
    cfg.pop("output", None)
    cfg.scene.pop("drop_height", None)
    return OmegaConf.to_yaml(cfg)


def similarity_ensemble(members, record_dt, reference=None, grid=np.linspace(-1.0, 1.0, 801)):
    """The similarity peak of an ensemble of forced entries that differ only in the phase of
    the body's particle lattice against the fluid's (``scene.drop_height`` within a particle
    spacing): ``members`` are their (scores, profiles) (``wedge_pressure``), ``record_dt`` the
    time between their surface records, ``reference`` (Cp_max, eta_max) or None. Returns a
    dict:

    - ``n_runs``; ``cp_max_mean``, ``cp_max_std``, ``eta_max_mean``, ``eta_max_std``: the mean
      and sample standard deviation of the runs' own medians (``Wedge.pressure_scores``), the
      spread a single run's figures carry;
    - ``cp_max_ensemble``, ``eta_max_ensemble``: the median over the window of the peak of the
      ensemble-mean profile. The mean is taken at times ``record_dt`` apart over the window the
      runs share, of each run's record nearest in time after contact (records are written at
      the first step after each record time, and the contact times differ), each
      interpolated onto ``grid`` in eta = z / (V t). A time where a run has no record within
      ``record_dt`` is left out. The noise of single profiles, which their largest value
      picks up, averages out of the mean profile;
    - with a reference, the signed errors ``error_*`` of these four (fractions of it).

    Also returns the mean profiles: (times after contact, ``grid``, Cp (record, grid)).
    """
    cps = np.array([m[0]["cp_max"] for m in members])
    etas = np.array([m[0]["eta_max"] for m in members])
    start = max(m[1][0][0] for m in members)
    end = min(m[1][0][-1] for m in members)
    count = int(np.floor((end - start) / record_dt + 0.5)) + 1 if end >= start else 0
    peaks, heights, times, means = [], [], [], []
    for t in start + record_dt * np.arange(count):
        profiles = []
        for _, (tau, cp, eta) in members:
            k = int(np.argmin(np.abs(tau - t)))
            if abs(tau[k] - t) <= record_dt:
                profiles.append(np.interp(grid, eta[k], cp[k], left=np.nan, right=np.nan))
        if len(profiles) < len(members):
            continue
        mean = np.mean(profiles, axis=0)  # NaN outside a profile's stations
        if np.all(np.isnan(mean)):
            continue
        i = int(np.nanargmax(mean))
        peaks.append(mean[i])
        heights.append(grid[i])
        times.append(t)
        means.append(mean)
    nan = float("nan")
    ddof = 1 if len(members) > 1 else 0
    out = {"n_runs": len(members),
           "cp_max_mean": float(cps.mean()), "cp_max_std": float(cps.std(ddof=ddof)),
           "eta_max_mean": float(etas.mean()), "eta_max_std": float(etas.std(ddof=ddof)),
           "ensemble_records": len(peaks),
           "cp_max_ensemble": float(np.median(peaks)) if peaks else nan,
           "eta_max_ensemble": float(np.median(heights)) if heights else nan}
    if reference is not None:
        cp_ref, eta_ref = reference
        out.update({"cp_max_reference": cp_ref, "eta_max_reference": eta_ref})
        for name, ref in (("cp_max", cp_ref), ("eta_max", eta_ref)):
            for stat in ("mean", "ensemble"):
                out[f"error_{name}_{stat}"] = out[f"{name}_{stat}"] / ref - 1.0
            out[f"error_{name}_std"] = out[f"{name}_std"] / ref
    return out, (np.array(times), grid, np.array(means).reshape(len(means), grid.size))


_Member = namedtuple("_Member", "drop run attrs scene scores profiles")


def pressure_ensembles(run_dirs, out=None, computed=None):
    """The rows of pressure_ensemble.csv: one per group of two or more forced entries in
    ``run_dirs`` with a similarity window that share everything but ``scene.drop_height``
    (``ensemble_key``), with ``similarity_ensemble``'s figures, the deadrise, the mean
    particle count, h / dx, the tank (width x water depth) and the runs. With ``out``, also
    draws them there (``ensemble_figure``) when there is a group. ``computed``:
    ``wedge_pressure``'s results by run directory (str) where they are at hand
    (``pressure_figure`` fills it)."""
    groups, drawn = {}, []
    for run in run_dirs:
        run = Path(run)
        if not (run / SURFACE_FILE).is_file():
            continue
        with open_surface(run) as d:
            attrs = dict(d.attrs)  # the run's attributes, and surface_dt
        scene = yaml.safe_load(attrs["config"])["scene"]
        if scene.get("motion") != "forced":
            continue
        scores, profiles = (computed or {}).get(str(run)) or wedge_pressure(run)
        if "cp_max" not in scores or profiles[0].size < 2:
            continue
        groups.setdefault(ensemble_key(attrs["config"]), []).append(
            _Member(float(scene.get("drop_height", 0.0)), run, attrs, scene, scores, profiles))
    rows = []
    for group in groups.values():
        if len(group) < 2:
            continue
        members = sorted(group, key=lambda m: (m.drop, str(m.run)))
        first = members[0]
        reference = ((first.scores["cp_max_reference"], first.scores["eta_max_reference"])
                     if "cp_max_reference" in first.scores else None)
        stats, mean = similarity_ensemble([(m.scores, m.profiles) for m in members],
                                          float(first.attrs["surface_dt"]), reference)
        rows.append({"deadrise": float(first.attrs["deadrise"]),
                     "n_particles": float(np.mean([m.attrs["n_particles"] for m in members])),
                     "h_dx": round(float(first.attrs["h"]) / float(first.attrs["dx"]), 3),
                     "tank": f"{first.scene['tank_width']:g} x {first.scene['water_depth']:g} m",
                     **stats, "runs": " ".join(str(m.run) for m in members)})
        drawn.append((rows[-1], [(m.scores["eta_max"], m.scores["cp_max"]) for m in members],
                      mean))
    if out is not None and drawn:
        ensemble_figure(drawn, out)
    return rows


def ensemble_figure(groups, out):
    """pressure_ensemble.png, a panel per ensemble: its mean profile at three times of the
    window, Wagner's outer solution, Zhao & Faltinsen's peak, each run's own (eta_max,
    Cp_max) and the peak of the mean profiles."""
    fig, axes = plt.subplots(len(groups), 1, figsize=(8, 3.6 * len(groups)), squeeze=False)
    for ax, (row, runs, (tau, grid, cp)) in zip(axes[:, 0], groups):
        _window_profiles(ax, tau, lambda k: grid, cp, f"mean of {row['n_runs']} runs, ",
                         (0.25, 0.5, 0.75), "-", lw=1)
        _reference_curves(ax, row, row["deadrise"])
        e, c = np.array(runs).T
        ax.plot(e, c, "o", color="0.5", ms=4, label="each run's peak (medians)")
        ax.plot(row["eta_max_ensemble"], row["cp_max_ensemble"], "rx", ms=10, mew=2,
                label=f"peak of the mean profiles: Cp {row['cp_max_ensemble']:.3g}")
        _similarity_frame(ax, max(c.max(), row.get("cp_max_reference", 0)),
                          f"{row['deadrise']:g} deg, {row['n_particles']:,.0f} particles, "
                          f"h/dx {row['h_dx']:g}, tank {row['tank']}, {row['n_runs']} "
                          f"drop heights")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def _window_profiles(ax, tau, heights, cp, label, times, style, **kwargs):
    """Cp against z / (V t) at the given fractions of a similarity window (records at
    ``tau``; ``heights(k)`` the eta of record k's points), in the line ``style``."""
    for frac in times:
        k = int(np.argmin(np.abs(tau - (tau[0] + frac * (tau[-1] - tau[0])))))
        ax.plot(heights(k), cp[k], style, label=f"{label}t = {tau[k] * 1e3:.1f} ms", **kwargs)


def _reference_curves(ax, scores, deadrise):
    """Wagner's outer solution and Zhao & Faltinsen's peak (where ``scores`` has it)."""
    eta = np.linspace(-1.0, 0.6, 300)
    ax.plot(eta, wagner_outer_cp(eta, deadrise), "k--", lw=1, label="Wagner (outer)")
    if "cp_max_reference" in scores:
        ax.plot(scores["eta_max_reference"], scores["cp_max_reference"], "k*", ms=12,
                label="Zhao & Faltinsen peak")


def _similarity_frame(ax, top, title):
    """Limits from the largest Cp drawn (``top``), labels, title and legend of a panel of
    Cp against z / (V t)."""
    ax.set_ylim(-0.1 * top, 1.6 * top)
    ax.set_xlim(-1.0, 1.2)
    ax.set_xlabel("z / (V t)")
    ax.set_ylabel("Cp = p / (0.5 rho V^2)")
    ax.set_title(title)
    ax.legend(fontsize=7)


def wagner_outer_cp(eta, deadrise):
    """Wagner's outer solution on a wedge at constant speed, Cp = pi / (tan b sqrt(1 - x^2))
    - x^2 / (1 - x^2) with x the distance from the keel over the wetted half-width, at heights
    eta = z / (V t) above the calm surface (x = 2 (eta + 1) / pi); NaN past the contact."""
    tb = math.tan(math.radians(deadrise))
    xi = 2.0 * (np.asarray(eta) + 1.0) / math.pi
    with np.errstate(invalid="ignore", divide="ignore"):
        cp = math.pi / (tb * np.sqrt(1.0 - xi * xi)) - xi * xi / (1.0 - xi * xi)
    return np.where((xi >= 0) & (xi < 1.0), cp, np.nan)


def pressure_figure(run_dirs, out, times=(0.25, 0.5, 0.75), jet_time=0.03, computed=None):
    """pressure.png: for each wedge run with a surface file, Cp against z / (V t) at the given
    fractions of its similarity window (both sides averaged), with Zhao & Faltinsen's peak and
    Wagner's outer solution (a free fall: with the wedge's speed at each record, unscored,
    ``free_fall_profiles``); for each run with gauges, their histories. Returns the rows of
    pressure.csv (one per run): the similarity scores, the jets at ``jet_time``
    (``jet_pressure``) and each gauge's noise (``gauge_noise`` with ``_gauge_panel``'s window
    and span; ``noise_<gauge>``, Pa). Each wedge's ``wedge_pressure`` goes into the dict
    ``computed`` too, by run directory, where one is given."""
    wedges = [Path(d) for d in run_dirs if (Path(d) / SURFACE_FILE).is_file()]
    gauged = [Path(d) for d in run_dirs if _has_gauges(d)]
    panels = len(wedges) + len(gauged)
    fig, axes = plt.subplots(max(panels, 1), 1, figsize=(8, 3.6 * max(panels, 1)),
                             squeeze=False)
    rows = []
    for ax, run in zip(axes[:, 0], wedges):
        attrs = _attrs(run)
        beta = attrs["deadrise"]
        if run_scene(run).motion == "free":  # no similarity window, nothing to score
            rows.append({"run": str(run)})
            _free_fall_panel(ax, run, attrs, times)
            continue
        scores, (tau, cp, heights) = result = wedge_pressure(run)
        if computed is not None:
            computed[str(run)] = result
        rows.append({"run": str(run), **scores})
        if tau.size == 0:
            ax.set_title(f"{run.name}: no record in the similarity window")
            continue
        _window_profiles(ax, tau, lambda k: heights[k], cp, "", times, ".-", ms=3, lw=0.8)
        _reference_curves(ax, scores, beta)
        ax.plot(scores["eta_max"], scores["cp_max"], "rx", ms=10, mew=2,
                label=f"sphflow peak (median): Cp {scores['cp_max']:.3g}")
        _similarity_frame(ax, max(scores["cp_max"], scores.get("cp_max_reference", 0)),
                          f"{run.name}: deadrise {beta:g} deg, dx = {attrs['dx'] * 1e3:.2f} mm")
    for ax, run in zip(axes[len(wedges):, 0], gauged):
        noise = {f"noise_{k}": v for k, v in gauge_noise(run, *_gauge_panel(ax, run)).items()}
        row = next((r for r in rows if r["run"] == str(run)), None)
        if row is None:
            rows.append(row := {"run": str(run)})
        row.update(noise)
    for row in rows:
        if Path(row["run"], "particles.nc").is_file() and "v0" in _attrs(row["run"]):
            row.update(jet_pressure(row["run"], jet_time))
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return rows


def _free_fall_panel(ax, run, attrs, times):
    """Cp against z / zeta of a free fall (``free_fall_profiles``), at the given
    fractions of the time from contact to 80% of the chine wetting, with Wagner's outer
    solution."""
    tau, cp, eta = free_fall_profiles(run)
    if tau.size == 0:
        ax.set_title(f"{run.name}: no record after contact")
        return
    _window_profiles(ax, tau, lambda k: eta[k], cp, "", times, ".-", ms=3, lw=0.8)
    _reference_curves(ax, {}, attrs["deadrise"])
    shown = cp[[int(np.argmin(np.abs(tau - (tau[0] + f * (tau[-1] - tau[0])))))
                for f in times]]
    _similarity_frame(ax, float(np.nanmax(shown)) if np.isfinite(shown).any() else 1.0,
                      f"{run.name}: free fall, deadrise {attrs['deadrise']:g} deg, V and "
                      "zeta the wedge's speed and depth at each record")
    ax.set_xlabel("z / zeta (zeta: the keel's depth; V t at a constant speed)")


def _attrs(run):
    with open_series(run) as s:
        return dict(s.attrs)


def _gauge_panel(ax, run):
    """The gauge histories of a run; Buchner's dam break in p / (rho g H) against
    t sqrt(g / H), with the data of P1. Returns the window and the span of ``gauge_noise``
    for it: 1 ms over the run's second half for a scene with an impact speed (after the
    wedge's pressure peak has passed its gauges), the plateau t sqrt(g / H) = 3.3 to 5 of
    Buchner's dam break with a window of 0.1 there, else 0.1 s over the run."""
    from ..reference import load_reference

    with open_series(run) as s:
        a = s.attrs
        buchner = a.get("scene") == "dam_break_buchner"
        height = a.get("column_height", 1.0)
        t = s.t.values * (math.sqrt(a["gravity"] / height) if buchner else 1.0)
        scale = a["rho0"] * a["gravity"] * height if buchner else 1e3
        for k, name in enumerate(s.gauge.values):
            ax.plot(t, s.gauge_p.values[:, k] / scale, lw=0.8, label=str(name))
    if buchner:
        ref = load_reference("dambreak_buchner2002_P1_pressure")
        ax.plot(ref["time"], ref["P1"], "k.", ms=4, label="Buchner (2002), P1")
        ax.set_xlim(1.5, 7.5)
        ax.set_ylim(-0.3, 1.6)
        ax.set_xlabel("t sqrt(g / H)")
        ax.set_ylabel("p / (rho g H)")
    else:
        ax.set_xlabel("t, s")
        ax.set_ylabel("p, kPa")
    ax.set_title(f"{run.name}: gauges, {a['n_particles']:,} particles")
    ax.legend(fontsize=7)
    if "v0" in a:
        return 1e-3, 0.5 * a["t_final"], None
    if buchner:
        unit = math.sqrt(height / a["gravity"])
        return 0.1 * unit, 3.3 * unit, 5.0 * unit
    return 0.1, None, None


def _has_gauges(run_dir):
    try:
        with open_series(run_dir) as s:
            return "gauge_p" in s
    except (OSError, ValueError):
        return False


def jet_pressure(run_dir, time=0.03, level=0.2):
    """How much pressure the jets of a wedge run carry at the snapshot nearest ``time`` (s):
    the fluid above the calm surface and beyond the chines, outside them (|x - x_keel| > B/2,
    with x_keel the body particles' mean x) or above them, where the flow has left the wedge
    and the surface is at the air's pressure. Returns a dict: the snapshot's time ``t``,
    ``n_jet`` such particles, ``jet_fraction_high`` the fraction of them above ``level``
    rho0 v0^2, ``jet_p_max`` and ``jet_p_p95`` (Pa); NaN without jet particles."""
    from ..store import open_particles

    with open_particles(run_dir) as d:
        k = int(np.argmin(np.abs(d.time.values - time)))
        t = float(d.time.values[k])
        kind = d.kind.values
        x, y, p = d.x.values[k], d.y.values[k], d.p.values[k]
    with open_series(run_dir) as s:
        a = dict(s.attrs)
        keel = float(np.interp(t, s.t.values, s.body_z.values)) + a["water_depth"]
    wedge = run_scene(run_dir)
    chine = keel + wedge.height  # the chines above the keel
    fluid = kind == 0
    outside = np.abs(x - x[kind == 2].mean()) > 0.5 * wedge.breadth
    pj = p[fluid & (y > a["water_depth"]) & (outside | (y > chine))]
    high = level * a["rho0"] * a["v0"] ** 2
    nan = float("nan")
    return {"t": t, "n_jet": int(pj.size),
            "jet_fraction_high": float(np.mean(pj > high)) if pj.size else nan,
            "jet_p_max": float(pj.max()) if pj.size else nan,
            "jet_p_p95": float(np.percentile(pj, 95)) if pj.size else nan}


def gauge_noise(run_dir, window, start=None, end=None):
    """Each gauge's noise: the RMS deviation (Pa) of its history from its own running mean
    over ``window`` seconds (the history resampled to its median step first, since steps
    vary), over the samples from ``start`` to ``end`` (s; default the whole run) from its
    first wet reading on; NaN for a gauge wet for less than two windows there. Returns
    {gauge name: noise}."""
    with open_series(run_dir) as s:
        t, p, names = s.t.values, s.gauge_p.values, [str(g) for g in s.gauge.values]
    step = float(np.median(np.diff(t)))
    grid = np.arange(t[0] if start is None else max(start, t[0]),
                     t[-1] if end is None else min(end, t[-1]), step)
    width = max(3, int(round(window / step)) | 1)  # odd, centred
    kernel = np.ones(width) / width
    out = {}
    for k, name in enumerate(names):
        pk = np.interp(grid, t, p[:, k])
        wet = np.flatnonzero(pk != 0.0)
        if wet.size < 2 * width:
            out[name] = float("nan")
            continue
        pk = pk[wet[0]:]
        smooth = np.convolve(pk, kernel, mode="valid")
        core = pk[width // 2: width // 2 + smooth.size]
        out[name] = float(np.sqrt(np.mean((core - smooth) ** 2)))
    return out
