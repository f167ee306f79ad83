"""Figs. 5-7 of the paper: how the grains move (velocity profiles, the shear-zone
thickness against the bin width, concentration)."""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np

from ..claims.paper import concentration_layer
from ..claims.verdicts import label
from ..core import paper
from ..core.io import open_dataset, params_of
from ..fit import fits as fitmod
from .common import band, finish_grid, open_profiles, panels, save, scene_title


def fig_velocity(inp, outputs, cfg):
    """Fig. 5: velocity profiles with the plug-parabola fits: beta per wall where the fit is
    per wall, its reported error, and the misfit (chi2/dof against the noise)."""
    profs = sorted(open_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
    fitd = {float(f.attrs["width"]): f for f in (open_dataset(p, stage="fit") for p in inp["fits"])}
    fig, axes = panels(len(profs), 2.4)
    for ax, d in zip(axes.flat, profs):
        b = float(d.attrs["half_width"])
        y = d["y_bin"].values
        ax.errorbar(y, d["u"].values, yerr=2 * d["u_se"].values, fmt="o", mfc="none", ms=3,
                    color="k", lw=0.8, label="DEM (±2 se)")
        f = fitd.get(2 * b)
        if f is not None:
            yy = np.linspace(-b, b, 400)
            err = float(f["beta_err"]) if "beta_err" in f else float(f["beta_se"])
            if float(d.attrs["tilt_deg"]) == 0:
                lab = f"fit: β = {float(f['beta']):.2f} ± {err:.2f} d"
            else:
                lab = (f"fit: β₋ = {float(f['beta_lower']):.1f}, β₊ = "
                       f"{float(f['beta_upper']):.1f} d")
            if "chi2_per_dof_noise" in f and np.isfinite(float(f["chi2_per_dof_noise"])):
                lab += f"\nχ²/dof vs noise {float(f['chi2_per_dof_noise']):.1f}"
            ax.plot(yy, fitmod.plug_parabola(yy, b, float(f["u_inf"]), float(f["us_lower"]),
                                             float(f["beta_lower"]), float(f["us_upper"]),
                                             float(f["beta_upper"])), "r-", lw=1, label=lab)
        n = len(np.unique(d["seed"].values)) if "seed" in d else 0
        ax.set_title(label(d) + f" ({n} seeds)" + ("" if int(d["flux_check"])
                                                          else " UNSTEADY"))
        ax.set_xlabel("y (d)")
        ax.set_xlim(-b, b)
        ax.set_ylim(0, 1.35)
        ax.legend(loc="lower center", fontsize=6, framealpha=0.9)
    for ax in axes[:, 0]:
        ax.set_ylabel("u = Δx/ΔX")
    finish_grid(fig, axes, len(profs), "Velocity profiles in vertical bins (cf. paper Fig. 5)",
                 outputs, cfg["dpi"])


def fig_beta(inp, outputs, cfg):
    """Fig. 6: shear-zone thickness against bin width; both series with the same kind of
    interval (±2 reported standard errors, which cover another realisation), the full
    column beside the lid scene where it was run, the rotation-blocked point and LAMMPS' runs
    (inputs `full`, `blocked`, `lammps`, `lammps_full`: fit files, any of them absent)."""
    d = open_dataset(inp["beta"], stage="fit")
    w = d["width"].values
    beta = d["beta"].values
    err = d["beta_err"].values if "beta_err" in d else d["beta_se"].values
    fig, ax = plt.subplots(figsize=(4.2, 3.1))
    n = d["n_seeds"].values if "n_seeds" in d else np.full(len(w), np.nan)
    seeds = (f"{int(np.nanmin(n))}" if np.nanmin(n) == np.nanmax(n) else
             f"{int(np.nanmin(n))}–{int(np.nanmax(n))}") if np.isfinite(n).all() else ""
    up = d["band_h_lo"].values / w if "band_h_lo" in d else np.full(len(w), np.nan)
    where = (f", band {up[0]:.2g} × 2b up" if np.isfinite(up).all() and np.allclose(up, up[0])
             else "")
    ax.errorbar(w, beta, yerr=2 * err, fmt="o", color="k", mfc="none", capsize=3,
                label=f"β, plug-parabola fit, lid scene{where} ({seeds} seeds)" if seeds
                else f"β, plug-parabola fit, lid scene{where}")
    # shape-free layer widths (no profile shape assumed): a parabolic layer of thickness
    # beta has delta_10 = 0.68 beta, so delta_10 / 0.68 is on beta's scale
    if "delta_10" in d:
        scale = 1.0 - math.sqrt(0.1)
        e10 = d["delta_10_err"].values if "delta_10_err" in d else d["delta_10_se"].values
        ax.errorbar(w + 0.8, d["delta_10"].values / scale, yerr=2 * e10 / scale,
                    fmt="s", color="C3", mfc="none", ms=4, capsize=2,
                    label="δ₁₀ / 0.68, shape-free")
    _other_series(ax, inp)
    for i in np.nonzero(d["merged"].values)[0]:
        ax.annotate("layers merge", (w[i], beta[i]), textcoords="offset points",
                    xytext=(5, 8), fontsize=7)
    ax.axhline(paper.BETA, color="C0", ls="--", lw=1, label=f"paper, experiment: ≈ {paper.BETA:g} d")
    ax.axhline(paper.BETA_NEDDERMAN, color="C1", ls=":", lw=1,
               label=f"Nedderman & Laohakul: ≈ {paper.BETA_NEDDERMAN:g} d")
    ax.set_xlabel("bin width 2b (d)")
    ax.set_ylabel("shear-zone thickness β (d)")
    ax.set_xlim(0, max(50, w.max() + 5))
    top = np.nanmax(beta + 2 * err) if np.isfinite(beta + 2 * err).any() else 10
    ax.set_ylim(0, max(12, top + 1))
    n_series = len(ax.get_legend_handles_labels()[1])
    if n_series > 5:   # many series: the legend beside the axes, off the data
        fig.set_size_inches(7.2, 3.1)   # (the layout engine makes room for it)
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=6, frameon=False)
    else:
        ax.legend(loc="upper left", fontsize=6, framealpha=0.9)   # the data rise to the right
    ax.set_title("β against 2b (cf. paper Fig. 6); bars: ±2 standard errors", fontsize=8)
    save(fig, outputs, cfg["dpi"])


def _other_series(ax, inp) -> None:
    """Fig. 6's other series beside the lid scene's (fit files: the free-surface column, the
    rotation-blocked bin, LAMMPS' lid scenes and free columns), each shifted off its width so
    the bars stay apart, labelled with its band's place and its seeds."""
    for extra, style, lab, dx in (
            (inp.get("full"), dict(fmt="D", color="C2", ms=5), "β, free-surface column", -0.8),
            (inp.get("blocked"), dict(fmt="^", color="C4", ms=5), "β, rotation blocked", -0.8),
            (inp.get("lammps"), dict(fmt="v", color="C5", ms=5),
             "β, LAMMPS (soft contacts), lid scene", -1.6),
            (inp.get("lammps_full"), dict(fmt="P", color="C6", ms=5),
             "β, LAMMPS, free-surface column", -2.4)):
        series = [open_dataset(p, stage="fit")
                  for p in ([extra] if isinstance(extra, str) else (extra or []))]
        if series and "band_h_lo" in series[0].attrs:   # how far from the plate its band sat
            f = series[0]
            lab += f", band {float(f.attrs['band_h_lo']) / float(f.attrs['width']):.2g} × 2b up"
        n_s = sorted({int(f.attrs["n_seeds"]) for f in series if "n_seeds" in f.attrs})
        if n_s:   # the seeds of every point of the series (they may differ)
            lab += (f" ({n_s[0]}" + (f"–{n_s[-1]}" if len(n_s) > 1 else "")
                    + f" seed{'s' * (n_s[-1] > 1)})")
        for f in series:
            e = float(f["beta_err"]) if "beta_err" in f else float(f["beta_se"])
            ax.errorbar(float(f.attrs["width"]) + dx, float(f["beta"]), yerr=2 * e,
                        mfc="none", capsize=2, label=lab, **style)
            lab = None


def fig_concentration(inp, outputs, cfg):
    """Fig. 7: concentration profiles, the experiment's sliding box beside the kernel's, with
    the dilated wall layer's thickness (the claims table's measure) and the paper's ≈ 10 d."""
    profs = sorted(open_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
    fig, axes = panels(len(profs), 2.5)
    fig.set_figwidth(max(fig.get_figwidth(), 7.0))   # room for the legend with few bins
    for ax, d in zip(axes.flat, profs):
        _concentration_panel(ax, d, claimed=d is profs[-1])
    axes[0, 0].set_ylabel("concentration C (area fraction)")
    handles, labels = axes.flat[len(profs) - 1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3 if len(profs) > 2 else 2,
               fontsize=7, frameon=False)
    finish_grid(fig, axes, len(profs), "Concentration profiles across the vertical bins "
                "(cf. paper Fig. 7)\nbands: ±2 standard errors of the seeds", outputs, cfg["dpi"])


def _concentration_panel(ax, d, claimed=False):
    """One bin: box and kernel C with their bands, the region within half a box of each
    wall (where the two measure different things, see the caption), the wall layer."""
    b = float(d.attrs["half_width"])
    y = d["y"].values
    prof = params_of(d).get("profile", {})
    box, kw = prof.get("box_width", math.nan), prof.get("kernel_width", math.nan)
    band(ax, y, d["C_kernel"], d["C_kernel_se"], color="C0", alpha=0.25)
    ax.plot(y, d["C_kernel"].values, "C0--", lw=0.8,
            label=f"Gaussian kernel (s.d. {kw:g} d) on grain centres")
    band(ax, y, d["C"], d["C_se"])
    ax.plot(y, d["C"].values, "k-", lw=1, label=f"sliding box {box:g} d (experiment's)")
    for side in (-1, 1):
        ax.axvspan(side * b, side * (b - box / 2), color="C1", alpha=0.15, lw=0,
                   label="within half a box of a wall" if side < 0 else None)
    layer = concentration_layer(d)
    plateau = float(np.mean(d["C"].values[np.abs(y) <= b / 4]))
    ax.hlines(plateau, -b / 4, b / 4, color="C3", lw=1.5, label="plateau (|y| ≤ b/4)")
    if np.isfinite(layer):
        for side in (-1, 1):
            ax.axvline(side * (b - layer), color="C3", ls="-.", lw=0.9,
                       label="our layer: C 95% of the way to the plateau" if side < 0 else None)
        ax.text(0.5, 0.04, f"our layer {layer:.1f} d" + (" (claims table)" if claimed else ""),
                transform=ax.transAxes, ha="center", fontsize=7, color="C3",
                bbox=dict(fc="white", ec="none", alpha=0.85, pad=1))
    paper_y = b - paper.CONCENTRATION_LAYER
    if paper_y > 0:
        for side in (-1, 1):
            ax.axvline(side * paper_y, color="C2", ls=":", lw=1.2,
                       label=f"paper's layer ≈ {paper.CONCENTRATION_LAYER:g} d"
                       if side < 0 else None)
    ax.set_xlim(-b, b)
    ax.set_title(scene_title(d))
    ax.set_xlabel("y (d)")
