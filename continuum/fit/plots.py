"""Figures of a fit: the data with the fitted curve and its confidence band, the residuals
(fit.png); the pairwise confidence regions and each parameter's chi^2 curve (corner.png); the
profile likelihood of each profiled parameter (profile.png); the model ranking (ranking.png).
matplotlib's object API (no pyplot state), written atomically."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter
from scipy import stats

from continuum.io.files import save_figure

from .data import SERIES

_COLORS = {"theta_t": "tab:red", "theta_r": "tab:blue", "ratio": "tab:purple"}


def _interval_text(est):
    lo, hi = est.ci95
    lo_s = "..." if lo is None else f"{lo:.4g}"
    hi_s = "..." if hi is None else f"{hi:.4g}"
    unit = f" {est.unit}" if est.unit else ""
    flag = "" if est.determined else f"  ({est.status})"
    return f"{est.name} = {est.value:.4g}{unit}  [{lo_s}, {hi_s}]{flag}"


def fit_png(path, result, title=""):
    """Data (error bars where sigma is given), the fitted curves with their 95 % band and the
    normalized residuals (y - m)/sigma; log time axis when the times span more than 50x."""
    prob = result.problem
    data = prob.data
    t = data.t
    positive = t[t > 0]
    log_t = positive.size > 1 and positive[-1] / positive[0] > 50
    if log_t:
        fine = np.geomspace(positive[0], t[-1], 240)
    else:
        fine = np.linspace(t[0], t[-1], 240)
    band = result.band(fine)
    temps = [s for s in prob.series if s in ("theta_t", "theta_r")]
    panels = (["temperature"] if temps else []) + (["ratio"] if "ratio" in prob.series else []) + ["residual"]
    heights = [3 if p != "residual" else 1.6 for p in panels]
    fig = Figure(figsize=(7.2, 1.2 + sum(heights)), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, gridspec_kw={"height_ratios": heights})
    axes = np.atleast_1d(axes)
    ax_of = dict(zip(panels, axes))
    ranges = {}
    for name in prob.series:
        ax = ax_of["ratio" if name == "ratio" else "temperature"]
        kind = SERIES[name]
        m = data.measured(name) & ((t > 0) if log_t else np.ones_like(t, bool))
        sig = data.sigma.get(name)
        color = _COLORS[name]
        if sig is not None:
            ax.errorbar(t[m], data.values[name][m], yerr=sig[m], fmt="o", ms=3, color=color, alpha=0.6,
                        elinewidth=0.8, label=f"{kind.label} measured")
        else:
            ax.plot(t[m], data.values[name][m], "o", ms=3, color=color, alpha=0.6,
                    label=f"{kind.label} measured (relative error {result.noise[name]['relative_error']:.2g}, estimated)")
        curve, lo, hi = band[name]
        window = _window(np.concatenate([data.values[name][m], curve]), log=name != "ratio")
        ranges.setdefault("ratio" if name == "ratio" else "temperature", []).extend(window)
        lo, hi = (np.clip(np.nan_to_num(b, nan=v, posinf=window[1], neginf=window[0]), *window)
                  for b, v in ((lo, window[0]), (hi, window[1])))
        ax.plot(fine, curve, "-", color="k" if name == "theta_t" else color, lw=1.4, label=f"{kind.label} fitted")
        ax.fill_between(fine, lo, hi, color=color, alpha=0.25, lw=0)
    for panel, ends in ranges.items():
        ax_of[panel].set_ylim(min(ends), max(ends))
    if "temperature" in ax_of:
        ax = ax_of["temperature"]
        ax.set_yscale("log")
        ax.set_ylabel(r"$\Theta$ [m$^2$/s$^2$]")
        ax.legend(loc="lower left", fontsize=7.5)
    if "ratio" in ax_of:
        ax_of["ratio"].set_ylabel(r"$\Theta_R/\Theta_T$")
        ax_of["ratio"].legend(loc="best", fontsize=7.5)
    ax = ax_of["residual"]
    for name, sl in prob.series_slices().items():
        rows = prob._rows[list(prob.series).index(name)]
        tt = t[rows]
        keep = tt > 0 if log_t else np.ones_like(tt, bool)
        ax.plot(tt[keep], result.residuals[sl][keep], "o", ms=3, color=_COLORS[name], label=SERIES[name].label)
        # the curve's 95 % band in the same units: (band - m)/sigma, sigma/|y| interpolated in t
        curve, lo, hi = band[name]
        rel = 1.0 / (np.abs(prob._y[list(prob.series).index(name)]) * prob.weights()[list(prob.series).index(name)])
        rel_f = np.interp(fine, tt, rel)
        rmax = max(2.5, float(np.max(np.abs(result.residuals))) + 0.3)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            b_lo, b_hi = ((np.clip(np.nan_to_num((b / curve - 1) / rel_f, nan=0.0), -2 * rmax, 2 * rmax))
                          for b in (lo, hi))
        ax.fill_between(fine, b_lo, b_hi, color=_COLORS[name], alpha=0.25,
                        lw=0, label=f"95 % band of the fitted {SERIES[name].label}")
    ax.axhline(0, color="k", lw=0.8)
    rmax = max(2.5, float(np.max(np.abs(result.residuals))) + 0.3)
    ax.set_ylim(-rmax - 1.6 * len(prob.series), rmax)  # room for the legend below the points
    for v in (-2, 2):
        ax.axhline(v, color="0.5", lw=0.8, ls="--")
    ax.set_ylabel(r"$(y - m)/\sigma$")
    ax.set_xlabel("t [s]")
    if log_t:
        ax.set_xscale("log")
    ax.legend(loc="lower left", fontsize=7, ncol=2 * len(prob.series))
    top = axes[0]
    lines = [_interval_text(result.parameters[n]) for n in prob.free]
    aicc = f"{result.aicc:.1f}" if math.isfinite(result.aicc) else "undefined"
    lines.append(f"chi2 = {result.chi2:.1f} for n = {result.n}, AICc = {aicc}")
    if result.goodness.get("verdict") == "model inadequate":
        lines.append("model inadequate: intervals widened by the Birge ratio")
    top.text(0.99, 0.98, "\n".join(lines), transform=top.transAxes, ha="right", va="top", fontsize=7.5,
             family="monospace", bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.6", alpha=0.9))
    label = title or f"{prob.setup.model} / {prob.setup.restitution} e ({prob.level}), 95 % intervals"
    top.set_title(label, fontsize=10)
    return save_figure(fig, path)


def _window(values, log):
    """The y range shown for ``values`` (data and fitted curve): a factor 30 beyond them on a log
    axis, a third of their span on a linear one (a band wider than that, e.g. of an inadequate
    model, is cut at the panel's edge)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v) & (v > 0)] if log else v[np.isfinite(v)]
    if not v.size:
        return (1e-3, 1.0) if log else (0.0, 1.0)
    lo, hi = float(v.min()), float(v.max())
    if log:
        return lo / 30.0, hi * 30.0
    pad = max(hi - lo, 1e-3 * max(abs(hi), 1e-300)) / 3.0
    return lo - pad, hi + pad


def profile_png(path, result):
    """Delta chi^2 of each profiled parameter against its value, with the quadratic (Wald)
    approximation, the 95 % threshold and the interval; None if nothing was profiled."""
    profiles = result.profiles
    if not profiles:
        return None
    n = len(profiles)
    ncols = min(3, n)
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(3.6 * ncols, 3.0 * nrows + 0.4), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    prob = result.problem
    for ax, (name, prof) in zip(axes, profiles.items()):
        par = prob.params[name]
        est = result.parameters[name]
        j = prob.free.index(name)
        se = math.sqrt(result.cov_z[j, j])
        x = prof.values
        top = max(2.5 * prof.threshold, 1.0)
        ax.plot(x, np.minimum(prof.delta_chi2, 1e9), "o-", ms=3, color="tab:blue", label="profile")
        zz = np.linspace(min(par.to_z(v) for v in x), max(par.to_z(v) for v in x), 200)
        # in Delta chi^2 (the covariance carries the Birge factor of an inadequate model)
        wald = result.inflation * ((zz - result.z[j]) / se) ** 2 if se > 0 else np.zeros_like(zz)
        ax.plot([par.from_z(v) for v in zz], wald, "--", color="0.4", lw=1, label="Wald (quadratic)")
        ax.axhline(prof.threshold, color="tab:red", lw=0.9, label=f"95 %: {prof.threshold:.2f}")
        for v in prof.interval:
            if v is not None:
                ax.axvline(v, color="tab:red", lw=0.8, ls=":")
        ax.axvline(est.value, color="k", lw=0.8)
        ax.set_ylim(-0.05 * top, top)
        _scale_axis(ax, "x", par, (math.log(min(x)), math.log(max(x))) if par.log else (0.0, 0.0))
        unit = f" [{par.unit}]" if par.unit else ""
        ax.set_xlabel(f"{name}{unit}")
        ax.set_ylabel(r"$\Delta\chi^2$")
        lo, hi = prof.interval
        ax.set_title(f"{name}: [{'...' if lo is None else f'{lo:.4g}'}, {'...' if hi is None else f'{hi:.4g}'}]"
                     f"\n{est.status}", fontsize=9)
        ax.legend(fontsize=6.5, loc="upper center")
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.suptitle(f"profile likelihood, {prob.setup.model} / {prob.setup.restitution} e", fontsize=10)
    return save_figure(fig, path)


def _z_window(result, j):
    """The range of fit coordinate j shown in the corner plot: the 95 % interval (profile or
    Wald) widened by a quarter, within the bounds and at most PROFILE_SPAN from the optimum."""
    from .estimate import PROFILE_SPAN
    prob = result.problem
    par = prob.params[prob.free[j]]
    est = result.parameters[prob.free[j]]
    z = result.z[j]
    lo, hi = (par.to_z(v) if v is not None else None for v in est.ci95)
    lo = z - PROFILE_SPAN if lo is None or not math.isfinite(lo) else lo
    hi = z + PROFILE_SPAN if hi is None or not math.isfinite(hi) else hi
    pad = 0.25 * (hi - lo) if hi > lo else 0.1
    lo, hi = max(lo - pad, z - PROFILE_SPAN, prob.z_lower[j]), min(hi + pad, z + PROFILE_SPAN, prob.z_upper[j])
    return lo, hi


def _scale_axis(ax, which, par, window):
    """Log scale (no minor labels) on axis ``which`` ("x" or "y") for a log coordinate whose z
    window spans more than a decade, else a linear axis with three major ticks."""
    axis = getattr(ax, f"{which}axis")
    if par.log and window[1] - window[0] > math.log(10.0):
        getattr(ax, f"set_{which}scale")("log")
        axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
        axis.set_minor_formatter(NullFormatter())
    else:
        axis.set_major_locator(MaxNLocator(3))


def corner_png(path, result):
    """Corner plot of the free parameters (SI axes; log for a log coordinate spanning more than a
    decade): below the diagonal the 95 % joint Wald region of each pair (Delta chi^2 = 5.99, chi^2
    with 2 degrees of freedom; 2 F(2, n - p) when a noise level is estimated) with the
    correlation; on the diagonal Delta chi^2 against the parameter, the Wald parabola and, for a
    profiled parameter, its profile, with the 95 % threshold and interval."""
    prob = result.problem
    names = list(prob.free)
    n = len(names)
    size = min(2.0, 12.0 / n)
    fig = Figure(figsize=(size * n + 0.8, size * n + 0.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(n, n, squeeze=False))
    corr = result.correlation
    windows = [_z_window(result, j) for j in range(n)]
    crit1 = result.quantile ** 2
    estimated = any(v["sigma"] == "estimated" for v in result.noise.values()) or result.inflation > 1
    crit2 = float(2 * stats.f.ppf(0.95, 2, result.n - n) if estimated else stats.chi2.ppf(0.95, 2))
    t = np.linspace(0, 2 * np.pi, 200)
    for i in range(n):
        pi = prob.params[names[i]]
        for j in range(n):
            ax = axes[i, j]
            if j > i:
                ax.set_visible(False)
                continue
            pj = prob.params[names[j]]
            if i == j:
                se = math.sqrt(result.cov_z[i, i])
                zz = np.linspace(*windows[i], 200)
                ax.plot([pi.from_z(v) for v in zz], ((zz - result.z[i]) / se) ** 2, "--", color="0.4", lw=1)
                prof = result.profiles.get(names[i])
                if prof is not None:  # in the units of the (inflated) Wald parabola
                    ax.plot(prof.values, np.minimum(prof.delta_chi2 / result.inflation, 1e9), "-", color="tab:blue",
                            lw=1.2)
                ax.axhline(crit1, color="tab:red", lw=0.8)
                for v in result.parameters[names[i]].ci95:
                    if v is not None:
                        ax.axvline(v, color="tab:red", lw=0.7, ls=":")
                ax.set_ylim(-0.1 * crit1, 2.5 * crit1)
                ax.set_title(f"{names[i]}: {result.parameters[names[i]].status}", fontsize=7)
            else:
                sub = result.cov_z[np.ix_([j, i], [j, i])]
                w, v = np.linalg.eigh(sub)
                circle = np.array([np.cos(t), np.sin(t)]) * np.sqrt(np.maximum(w, 0.0) * crit2)[:, None]
                ell = v @ circle
                zx = np.clip(result.z[j] + ell[0], *windows[j])
                zy = np.clip(result.z[i] + ell[1], *windows[i])
                ax.plot([pj.from_z(a) for a in zx], [pi.from_z(b) for b in zy], color="tab:blue", lw=1)
                ax.plot(pj.from_z(result.z[j]), pi.from_z(result.z[i]), "k+", ms=6)
                ax.text(0.04, 0.88, f"r = {corr[i, j]:+.2f}", transform=ax.transAxes, fontsize=7)
                ax.set_ylim(pi.from_z(windows[i][0]), pi.from_z(windows[i][1]))
                _scale_axis(ax, "y", pi, windows[i])
            ax.set_xlim(pj.from_z(windows[j][0]), pj.from_z(windows[j][1]))
            _scale_axis(ax, "x", pj, windows[j])
            ax.tick_params(which="both", labelsize=6)
            if i == n - 1:
                ax.set_xlabel(names[j] + (f" [{pj.unit}]" if pj.unit else ""), fontsize=8)
            else:
                ax.tick_params(which="both", labelbottom=False)
            if i == j:
                ax.tick_params(which="both", labelleft=False, left=False)
            elif j == 0:
                ax.set_ylabel(names[i] + (f" [{pi.unit}]" if pi.unit else ""), fontsize=8)
            else:
                ax.tick_params(which="both", labelleft=False)
    fig.suptitle(f"{prob.setup.model} / {prob.setup.restitution} e: 95 % joint regions (Wald); diagonal "
                 r"$\Delta\chi^2$: dashed Wald, solid profile, red 95 % threshold", fontsize=9)
    return save_figure(fig, path)


def ranking_png(path, comparison):
    """delta AICc (symmetric-log axis) and held-out rms of every ranked candidate, best on top."""
    rows = comparison.ranked
    if not rows:
        return None
    fig = Figure(figsize=(9, 0.45 * len(rows) + 1.4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2, sharey=True)
    y = np.arange(len(rows))[::-1]
    labels = [r.label for r in rows]
    d = [max(r.delta_aicc, 0.0) for r in rows]
    ax1.barh(y, d, color=["tab:green" if v < 2 else "tab:orange" if v < 10 else "tab:gray" for v in d])
    ax1.set_xscale("symlog", linthresh=1.0)
    for yi, v in zip(y, d):
        ax1.text(v, yi, f" {v:.3g}", va="center", fontsize=7.5)
    ax1.set_xlim(0, max(10.0, 30 * max(d)))
    ax1.set_yticks(y, labels, fontsize=8)
    ax1.set_xlabel(r"$\Delta$AICc (0 = best; > 10: no support)")
    ho = [np.nan if r.holdout_rms is None else r.holdout_rms for r in rows]
    ax2.barh(y, ho, color="tab:blue")
    for yi, v in zip(y, ho):
        if np.isfinite(v):
            ax2.text(v, yi, f" {v:.3g}", va="center", fontsize=7.5)
    finite = [v for v in ho if np.isfinite(v)]
    if finite:
        ax2.set_xlim(min(0.5, 0.8 * min(finite)), 3 * max(finite + [2.0]))
    ax2.axvline(1.0, color="k", lw=0.8, ls="--")
    ax2.set_xscale("log")
    ax2.set_xlabel(f"held-out rms of (y - m)/sigma (last {comparison.holdout:.0%} of the times)")
    fig.suptitle("model ranking on the same data", fontsize=10)
    return save_figure(fig, path)
