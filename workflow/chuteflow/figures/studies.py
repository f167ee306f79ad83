"""Figures of our studies beside the paper: the speed-accuracy trade-off."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..core.io import open_dataset
from .common import save


def fig_tradeoff(inp, outputs, cfg):
    """Pareto figure of the speed-accuracy study: u(y) and beta error against DEM time,
    and beta against the plate travel averaged over (seeds x windows)."""
    d = open_dataset(inp["summary"], stage="tradeoff")
    names = [str(n) for n in d["point"].values]
    t = d["dem_seconds"].values
    width = d["width"].values
    fig, axs = plt.subplots(1, 3, figsize=(11.5, 3.8))
    shown = sorted(set(width[np.isfinite(d["beta"].values)]))   # widths with a result
    markers = {w: m for w, m in zip(sorted(set(width)), "osD^v")}
    for ax, key, lab in ((axs[0], "u_rms_error", "rms error of u(y) vs reference"),
                         (axs[1], "beta_error", "|β − β_ref| (d)")):
        e = d[key].values
        ok = np.isfinite(e) & np.isfinite(t)
        par = d["pareto"].values.astype(bool) & ok
        for w in shown:
            sel = ok & (width == w)
            ax.scatter(t[sel & ~par], e[sel & ~par], s=14, c="0.5", marker=markers[w],
                       label=f"2b = {w:g}")
            ax.scatter(t[sel & par], e[sel & par], s=20, c="C3", marker=markers[w],
                       label=f"Pareto front, 2b = {w:g}")
        if key == "beta_error":
            se = d["beta_error_se"].values
            ax.errorbar(t[ok], e[ok], yerr=se[ok], fmt="none", ecolor="0.7", lw=0.6, zorder=0)
            ax.axhline(0.3, color="C0", lw=0.8, ls="--")
            ax.text(t[ok].min() if ok.any() else 1, 0.31, "±0.3 d target", fontsize=6,
                    color="C0")
        for i in np.nonzero(ok)[0]:
            ax.annotate(names[i], (t[i], e[i]), fontsize=5, xytext=(2, 2),
                        textcoords="offset points")
        ax.set_xscale("log")
        ax.set_xlabel("DEM wall time, all seeds (s, one core)")
        ax.set_ylabel(lab)
    axs[0].legend(fontsize=5.5)
    # (c) statistics: beta against plate travel used (seeds x windows x 10 d)
    ax = axs[2]
    b, se, tr = d["beta"].values, d["beta_se"].values, d["travel_used"].values
    for w in shown:
        sel = np.isfinite(b) & np.isfinite(tr) & (width == w)
        ax.errorbar(tr[sel], b[sel], yerr=1.96 * np.nan_to_num(se[sel]), fmt=markers[w], ms=3,
                    lw=0.7, capsize=2, label=f"2b = {w:g} (95% bootstrap)")
        for i in np.nonzero(sel)[0]:
            ax.annotate(names[i], (tr[i], b[i]), fontsize=5, xytext=(2, 2),
                        textcoords="offset points")
    ax.set_xscale("log")
    ax.set_xticks([30, 60, 120, 240, 480])
    ax.xaxis.set_major_formatter(plt.matplotlib.ticker.ScalarFormatter())
    ax.xaxis.set_minor_formatter(plt.matplotlib.ticker.NullFormatter())
    ax.set_xlabel("plate travel averaged, seeds × windows (d)")
    ax.set_ylabel("β (d)")
    ax.legend(fontsize=5.5)
    failed = [n for n, f in zip(names, d["failed"].values) if f]
    fig.suptitle("Speed against accuracy (reference: " + d.attrs["reference"] + " of each scene)"
                 + (f"\nstopped by a guard: {', '.join(failed)}" if failed else ""), fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    save(fig, outputs, cfg["dpi"])


def u_side_by_side(groups: list[str], sources: list[tuple], out, title: str,
                   subtitle=None) -> None:
    """u(y) of each group from several studies, one panel a group, ±2 s.e. bands (the
    studies' comparisons: margins, engines).  `sources`: (folder with profiles/, label,
    line style); `subtitle(group)` adds to a panel's title."""
    from pathlib import Path

    fig, axes = plt.subplots(1, len(groups), figsize=(3.6 * len(groups) + 0.6, 3.4),
                             squeeze=False)
    for ax, g in zip(axes[0], groups):
        for folder, label, style in sources:
            p = open_dataset(Path(folder) / "profiles" / f"{g}.nc")
            y, u, se = p["y_bin"].values, p["u"].values, p["u_se"].values
            ax.plot(y, u, style, label=label)
            ax.fill_between(y, u - 2 * se, u + 2 * se, alpha=0.25)
        extra = f" ({subtitle(g)})" if subtitle else ""
        ax.set_title(f"2b = {2 * float(p.attrs['half_width']):g} d{extra}", fontsize=9)
        ax.set_xlabel("y (d)")
    axes[0][0].set_ylabel("u / V")
    axes[0][0].legend(fontsize=7, loc="lower center")
    fig.suptitle(title, fontsize=9)
    Path(out).parent.mkdir(exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
