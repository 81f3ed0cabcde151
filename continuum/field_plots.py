"""PNG figures of a field run: snapshots of Theta_T and the cooling curve (mean, min, max)."""

from __future__ import annotations

from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from .output import save_figure


def _slice(data):
    if data.ndim == 3:  # mid-plane normal to x
        return data[data.shape[0] // 2]
    return data


def snapshots_png(path, grid, snapshots, title=""):
    """Theta_T at the first, a middle and the last stored frame (2D/3D maps, 1D profiles)."""
    times = sorted(snapshots)
    picks = [times[0], times[len(times) // 2], times[-1]]
    fig = Figure(figsize=(11, 3.6), layout="constrained")
    axes = fig.subplots(1, 3)
    for ax, t in zip(axes, picks):
        data = snapshots[t]
        if data.ndim == 1:
            ax.semilogy(grid.axes_coords[0], data, color="tab:red")
            ax.set_xlabel("x [m]")
            ax.set_ylabel(r"$\Theta_T$ [m$^2$/s$^2$]")
        else:
            d = _slice(data)
            ax_i, ax_j = (1, 2) if data.ndim == 3 else (0, 1)
            (x0, x1), (y0, y1) = grid.axes_bounds[ax_i], grid.axes_bounds[ax_j]
            im = ax.imshow(d.T, origin="lower", extent=(x0, x1, y0, y1), cmap="inferno",
                           norm=LogNorm(vmin=max(d.min(), 1e-300), vmax=d.max()), aspect="equal")
            fig.colorbar(im, ax=ax, label=r"$\Theta_T$ [m$^2$/s$^2$]")
            names = "xyz"
            ax.set_xlabel(f"{names[ax_i]} [m]")
            ax.set_ylabel(f"{names[ax_j]} [m]")
            if data.ndim == 3:
                ax.set_title(f"mid-plane x = const, t = {t:.3g} s", fontsize=9)
        if data.ndim != 3:
            ax.set_title(f"t = {t:.3g} s", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    save_figure(fig, path)


def cooling_png(path, t, mean, lo, hi, title="", homogeneous=None):
    """Mass-weighted mean, minimum and maximum of Theta_T against time (log axes)."""
    fig = Figure(figsize=(6, 4.2), layout="constrained")
    ax = fig.subplots()
    sel = t > 0
    ax.loglog(t[sel], mean[sel], color="k", label="mean (mass-weighted)")
    ax.fill_between(t[sel], lo[sel], hi[sel], color="tab:orange", alpha=0.3, label="min-max")
    if homogeneous is not None:
        ht, hth, label = homogeneous
        s = ht > 0
        ax.loglog(ht[s], hth[s], color="tab:blue", ls="--", label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\Theta_T$ [m$^2$/s$^2$]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    save_figure(fig, path)
