"""PNG figures of a field run: snapshots of the fields and the cooling curve.

Snapshots take dicts of cell arrays per frame time (the PDEs' ``snapshot_fields``): ``theta_t``
and, where present, ``theta_r`` [m^2/s^2], ``phi`` and ``u`` [m/s] (the hydrodynamic level).
Every quantity has one colour scale over all frames; the temperatures are shown against their
mean at each frame (the cooling itself is cooling.png's), so that the structure stays readable
over decades of cooling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import matplotlib
import numpy as np
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import LogFormatterSciNotation, LogLocator, MaxNLocator, NullFormatter

from continuum.io.files import save_figure

_LABEL = {"phi": r"$\phi$", "theta_t": r"$\Theta_T$", "theta_r": r"$\Theta_R$"}


def _picks(times, n):
    idx = np.unique(np.round(np.linspace(0, len(times) - 1, min(n, len(times)))).astype(int))
    return [times[i] for i in idx]


def _as_fields(snap):
    """A snapshot as a dict of arrays (an array alone is Theta_T)."""
    return snap if isinstance(snap, dict) else {"theta_t": np.asarray(snap)}


def log_ticks(axis, lo, hi):
    """Readable ticks on a log axis from ``lo`` to ``hi``: 1-2-5 labels when it spans less than
    2.5 decades (matplotlib labels every minor tick there, and they overlap), else decades only."""
    if not (lo > 0 and hi > lo and math.isfinite(hi)):
        return
    axis.set_minor_formatter(NullFormatter())
    if math.log10(hi / lo) < 2.5:
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(LogFormatterSciNotation(labelOnlyBase=False))
        axis.set_minor_locator(LogLocator(base=10, subs=np.arange(1.0, 10.0)))


def snapshots_png(path, grid, snapshots, title="", n=5):
    """The fields at up to ``n`` of the stored frames: 2D/3D maps (3D: the mid-plane normal to x),
    phi with velocity arrows (hydrodynamic level), Theta_T and Theta_R (Model II) over their frame
    means, one colour scale per quantity; 1D profiles. Wide boxes put the frames in rows."""
    times = sorted(snapshots)
    picks = _picks(times, n)
    frames = [_as_fields(snapshots[t]) for t in picks]
    if grid.num_axes == 1:
        fig = _profiles(grid, picks, frames)
    else:
        fig = _maps(grid, picks, frames)
    if title or grid.num_axes == 3:
        fig.suptitle(title + ("; the mid-plane x = const" if grid.num_axes == 3 else ""), fontsize=10)
    save_figure(fig, path)


def _profiles(grid, picks, frames):
    x = grid.axes_coords[0]
    names = [k for k in ("phi", "u", "theta_t", "theta_r") if k in frames[0]]
    fig = Figure(figsize=(3.6 * len(names) + 0.6, 3.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(names), squeeze=False)[0])
    cmap = matplotlib.colormaps["viridis"]
    label = {"phi": r"$\phi$", "u": r"$u_x$ [m/s]", "theta_t": r"$\Theta_T$ [m$^2$/s$^2$]",
             "theta_r": r"$\Theta_R$ [m$^2$/s$^2$]"}
    for ax, name in zip(axes, names):
        for i, (t, f) in enumerate(zip(picks, frames)):
            y = f[name][0] if name == "u" else f[name]
            col = cmap(i / max(len(picks) - 1, 1))
            if name.startswith("theta"):
                ax.semilogy(x, y, color=col, label=f"t = {t:.3g} s")
            else:
                ax.plot(x, y, color=col, label=f"t = {t:.3g} s")
        ax.set_xlabel("x [m]")
        ax.set_ylabel(label[name])
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    return fig


def _maps(grid, picks, frames):
    nd = grid.num_axes
    sl = (lambda a: a[a.shape[0] // 2]) if nd == 3 else (lambda a: a)
    ai, aj = (1, 2) if nd == 3 else (0, 1)
    (x0, x1), (y0, y1) = grid.axes_bounds[ai], grid.axes_bounds[aj]
    aspect = (x1 - x0) / (y1 - y0)
    rows = [k for k in ("phi", "theta_t", "theta_r") if k in frames[0] and (k != "phi" or "u" in frames[0])]
    wide = aspect > 2.0 or aspect < 0.5
    nq, nt = len(rows), len(picks)
    # the panel of one map, in inches, with the box's aspect ratio
    pw = 4.2 if wide else 2.8
    ph = max(0.8, min(pw / aspect, 4.2))
    shape = (nt, nq) if wide else (nq, nt)
    # room for the titles and axis labels around each map, and the colour bars
    fig = Figure(figsize=((pw + 0.8) * shape[1] + (0.0 if wide else 1.2), (ph + 0.75) * shape[0] + (1.1 if wide else 0.5)),
                 layout="constrained")
    axes = fig.subplots(*shape, squeeze=False)

    def ax_of(q, c):
        return axes[c, q] if wide else axes[q, c]

    data = {q: [sl(f[q]) for f in frames] for q in rows}
    means = {q: [float(np.mean(d)) for d in data[q]] for q in rows if q != "phi"}
    norms = {}
    for q in rows:
        if q == "phi":
            norms[q] = Normalize(min(d.min() for d in data[q]), max(d.max() for d in data[q]))
        else:
            data[q], norms[q] = _relative(data[q], means[q])
    # arrows scaled per frame (the fastest arrow 1/12 of the box): the flow of a cooling gas slows
    # as sqrt(Theta), so one scale for all frames would hide the late vortices; each title gives its max
    u_max = None
    if "u" in frames[0]:
        u_max = [float(np.max(np.sqrt(np.sum(f["u"] ** 2, axis=0)))) for f in frames]
    cmaps = {"phi": "viridis", "theta_t": "inferno", "theta_r": "magma"}
    images = {}
    for c, (t, f) in enumerate(zip(picks, frames)):
        for q, name in enumerate(rows):
            ax = ax_of(q, c)
            im = ax.imshow(data[name][c].T, origin="lower", extent=(x0, x1, y0, y1), cmap=cmaps[name],
                           norm=norms[name], interpolation="nearest")
            images[name] = im
            head = f"t = {t:.3g} s"
            if name == "phi" and u_max is not None:
                qscale = u_max[c] / ((x1 - x0) / 12.0) if u_max[c] > 0 else 1.0
                _arrows(ax, f["u"], sl, ai, aj, (x0, x1, y0, y1), data[name][c].shape, qscale)
                head += ("\n" if not wide else ", ") + f"max |u| = {u_max[c]:.2g} m/s"
            if name != "phi":
                head += ("\n" if not wide else ", ") + f"mean {_LABEL[name]} = {means[name][c]:.3g} m$^2$/s$^2$"
            ax.set_title(head, fontsize=8)
            ax.set_xlabel(f"{'xyz'[ai]} [m]", fontsize=8)
            ax.set_ylabel(f"{'xyz'[aj]} [m]", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.xaxis.set_major_locator(MaxNLocator(4))
            ax.yaxis.set_major_locator(MaxNLocator(4))
    for q, name in enumerate(rows):
        line = [ax_of(q, c) for c in range(nt)]
        if name == "phi":
            label = r"$\phi$" + (" (arrows: velocity, scaled per frame)" if u_max else "")
        else:
            label = f"{_LABEL[name]} / its mean at t"
        fig.colorbar(images[name], ax=line, label=label, shrink=0.9,
                     orientation="horizontal" if wide else "vertical", location="bottom" if wide else "right")
    return fig


def _relative(data, means):
    """The arrays over their means and one colour norm for all of them: log colours where they
    vary over more than a decade, else linear."""
    rel = [d / m if m > 0 else np.ones_like(d) for d, m in zip(data, means)]
    lo, hi = min(float(r.min()) for r in rel), max(float(r.max()) for r in rel)
    lo = max(lo, 1e-12 * hi)
    norm = (LogNorm(lo, hi) if hi > 10.0 * lo
            else Normalize(lo, hi) if hi > lo * (1 + 1e-9) else Normalize(lo * 0.99, hi * 1.01))
    return rel, norm


@dataclass
class MeshGeometry:
    """An unstructured mesh for the figures: ``points`` (n, 3) [m], ``cells`` (m, k) vertex
    indices of one cell type (triangles, quads, tetrahedra, hexahedra or lines), its
    topological dimension ``dim``; the fields are arrays over the points (P1 nodal values)."""

    points: np.ndarray
    cells: np.ndarray
    dim: int


def mesh_snapshots_png(path, mesh: MeshGeometry, snapshots, title="", n=5):
    """The nodal fields of an unstructured mesh at up to ``n`` frames (dicts of arrays over the
    points, as snapshots_png): 2D maps with matplotlib's tripcolor on the mesh's triangles
    (quadrilaterals split in two); 3D the nodes within half a cell size of the mid-plane normal to
    y, triangulated in (x, z) (a slice); 1D profiles. Theta_T (and Theta_R) over its node mean at
    each frame, one colour scale per quantity."""
    from matplotlib.tri import Triangulation

    times = sorted(snapshots)
    picks = _picks(times, n)
    frames = [_as_fields(snapshots[t]) for t in picks]
    names = [k for k in ("theta_t", "theta_r") if k in frames[0]]
    pts = np.asarray(mesh.points, float)
    if mesh.dim == 1:
        order = np.argsort(pts[:, 0])
        fig = Figure(figsize=(3.6 * len(names) + 0.6, 3.6), layout="constrained")
        axes = fig.subplots(1, len(names), squeeze=False)[0]
        cmap = matplotlib.colormaps["viridis"]
        for ax, name in zip(axes, names):
            for i, (t, f) in enumerate(zip(picks, frames)):
                ax.semilogy(pts[order, 0], np.asarray(f[name])[order], color=cmap(i / max(len(picks) - 1, 1)),
                            label=f"t = {t:.3g} s")
            ax.set_xlabel("x [m]")
            ax.set_ylabel(f"{_LABEL[name]} [m$^2$/s$^2$]")
            ax.grid(True, which="both", alpha=0.3)
        axes[0].legend(fontsize=7)
        if title:
            fig.suptitle(title, fontsize=10)
        save_figure(fig, path)
        return
    cells = np.asarray(mesh.cells)
    if mesh.dim == 2:
        tris = cells if cells.shape[1] == 3 else np.concatenate([cells[:, [0, 1, 2]], cells[:, [0, 2, 3]]])
        sel = np.arange(pts.shape[0])
        tri = Triangulation(pts[:, 0], pts[:, 1], tris)
        axis_names = ("x", "y")
        extent = pts[:, :2]
    else:
        # half the mean edge of a cell: the nodes of a band as thick as one cell around y = centre
        edge = float(np.mean(np.linalg.norm(pts[cells[:, 1]] - pts[cells[:, 0]], axis=1)))
        y0 = 0.5 * (pts[:, 1].min() + pts[:, 1].max())
        sel = np.flatnonzero(np.abs(pts[:, 1] - y0) <= 0.5 * edge)
        tri = Triangulation(pts[sel, 0], pts[sel, 2])
        axis_names = ("x", "z")
        extent = pts[sel][:, [0, 2]]
    width, height = np.ptp(extent, axis=0)
    pw = 2.8
    ph = max(0.8, min(pw * height / width, 4.2))
    fig = Figure(figsize=((pw + 0.8) * len(picks) + 1.2, (ph + 0.75) * len(names) + 0.5), layout="constrained")
    axes = fig.subplots(len(names), len(picks), squeeze=False)
    cmaps = {"theta_t": "inferno", "theta_r": "magma"}
    for q, name in enumerate(names):
        vals = [np.asarray(f[name], float) for f in frames]
        means = [float(np.mean(v)) for v in vals]
        rel, norm = _relative([v[sel] for v in vals], means)
        for c, t in enumerate(picks):
            ax = axes[q, c]
            im = ax.tripcolor(tri, rel[c], shading="gouraud", cmap=cmaps[name], norm=norm)
            ax.set_aspect("equal")
            ax.set_title(f"t = {t:.3g} s\nnode mean {_LABEL[name]} = {means[c]:.3g} m$^2$/s$^2$", fontsize=8)
            ax.set_xlabel(f"{axis_names[0]} [m]", fontsize=8)
            ax.set_ylabel(f"{axis_names[1]} [m]", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.xaxis.set_major_locator(MaxNLocator(4))
            ax.yaxis.set_major_locator(MaxNLocator(4))
        fig.colorbar(im, ax=list(axes[q]), label=f"{_LABEL[name]} / its node mean at t", shrink=0.9)
    if title or mesh.dim == 3:
        fig.suptitle(title + ("; the nodes within half a cell of the mid-plane y = const" if mesh.dim == 3 else ""),
                     fontsize=10)
    save_figure(fig, path)


def _arrows(ax, u, sl, ai, aj, extent, shape, qscale):
    x0, x1, y0, y1 = extent
    xs = np.linspace(x0, x1, shape[0], endpoint=False) + 0.5 * (x1 - x0) / shape[0]
    ys = np.linspace(y0, y1, shape[1], endpoint=False) + 0.5 * (y1 - y0) / shape[1]
    stride = max(1, shape[0] // 16), max(1, shape[1] // 16)
    ui = sl(u[ai]) if u.shape[0] > ai else np.zeros(shape)
    uj = sl(u[aj]) if u.shape[0] > aj else np.zeros(shape)
    X, Y = np.meshgrid(xs[::stride[0]], ys[::stride[1]], indexing="ij")
    ax.quiver(X, Y, ui[::stride[0], ::stride[1]], uj[::stride[0], ::stride[1]], color="w",
              scale_units="xy", angles="xy", scale=qscale, width=0.004)


def cooling_png(path, t, mean, lo, hi, title="", homogeneous=None, theta_r=None, log_time=True):
    """Mass-weighted mean, minimum and maximum of Theta_T against time (log Theta; log t unless
    ``log_time`` is false), the mean Theta_R (``theta_r``) and a homogeneous reference curve
    (``homogeneous`` = (t, Theta_T, label)). ``lo``, ``hi`` None: a homogeneous run (one curve)."""
    fig = Figure(figsize=(6, 4.2), layout="constrained")
    ax = fig.subplots()
    t = np.asarray(t, float)
    mean = np.asarray(mean, float)
    sel = t > 0 if log_time else np.ones(t.shape, bool)
    band = lo is not None and hi is not None
    ax.plot(t[sel], mean[sel], color="k", label=r"mean $\Theta_T$ (mass-weighted)" if band else r"$\Theta_T$")
    ys = [mean[sel]]
    if band:
        ax.fill_between(t[sel], np.asarray(lo)[sel], np.asarray(hi)[sel], color="tab:orange", alpha=0.3,
                        label=r"$\Theta_T$ min-max")
        ys += [np.asarray(lo)[sel], np.asarray(hi)[sel]]
    if theta_r is not None:
        ax.plot(t[sel], np.asarray(theta_r)[sel], color="tab:red", ls=":", lw=1.8,
                label=r"mean $\Theta_R$" if band else r"$\Theta_R$")
        ys.append(np.asarray(theta_r)[sel])
    if homogeneous is not None:
        ht, hth, label = homogeneous
        ht = np.asarray(ht, float)
        s = ht > 0 if log_time else np.ones(ht.shape, bool)
        ax.plot(ht[s], np.asarray(hth)[s], color="tab:blue", ls="--", label=label)
        ys.append(np.asarray(hth)[s])
    ax.set_yscale("log")
    if log_time:
        ax.set_xscale("log")
        if np.any(sel):
            log_ticks(ax.xaxis, float(t[sel].min()), float(t[sel].max()))
    else:
        ax.set_xlim(0.0, float(t.max()))
    vals = np.concatenate([y[y > 0] for y in ys if np.any(y > 0)]) if ys else np.array([])
    if vals.size:
        log_ticks(ax.yaxis, float(vals.min()), float(vals.max()))
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\Theta$ [m$^2$/s$^2$]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    save_figure(fig, path)
