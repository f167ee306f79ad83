"""Figs. 11 and 13 and the theories' comparison: the model (eq. 4, 6, 9) and the nonlocal
fluidity against the DEM profiles, and the fitted dtau against 2b and the stress."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .. import model, paper
from ..io import open_dataset
from .common import finish_grid, panels, save


def _fig_model(inp, outputs, cfg, title, key):
    pred = open_dataset(inp["predictions"], stage="model")
    tilt = pred["tilt_deg"].values
    free = np.array([not str(n).endswith("blocked") for n in pred["scene"].values])
    if key == "width":
        keep = free & (tilt == 0)
    else:  # the tilt series: the width of the tilted bins, every tilt
        tilted_w = set(pred["width"].values[free & (tilt > 0)])
        keep = free & np.isin(pred["width"].values, list(tilted_w))
    idx = np.nonzero(keep)[0]
    order = idx[np.argsort(pred[key].values[idx])]
    names = [str(pred["scene"].values[i]) for i in order]
    fig, axes = panels(len(names), 2.4)
    a, dt = pred.attrs["alpha"], pred.attrs["dtau"]
    for ax, i in zip(axes.flat, order):
        y = pred["y_bin"].values[i]
        ok = np.isfinite(y)
        w, t = float(pred["width"][i]), float(pred["tilt_deg"][i])
        b = w / 2
        ax.errorbar(y[ok], pred["u_dem"].values[i][ok], yerr=pred["u_dem_se"].values[i][ok],
                    fmt="o", mfc="none", ms=3.5, color="k", lw=0.8, label="DEM")
        yy = np.linspace(-b, b, 300)
        try:
            ax.plot(yy, model.velocity_profile(yy, b, t, a, dt, pred.attrs["phi_deg"]), "r-",
                    lw=1, label="eq. 6/9")
        except model.ModelError:
            pass
        ax.plot(y[ok], pred["u_model_measured_stress"].values[i][ok], "C0--", lw=1,
                label="eq. 4, DEM stresses")
        if "u_model_paper" in pred:  # the paper's alpha, dtau, phi: the baseline
            ax.plot(y[ok], pred["u_model_paper"].values[i][ok], ":", color="0.4", lw=1.2,
                    label="paper's α, Δτ, φ")
        flag = " *" if int(pred["beyond_validity"][i]) else ""
        ax.set_title((f"2b = {w:g}" if key == "width" else f"θ = {t:g}°") + flag
                     + f"\nrms {float(pred['rms_error'][i]):.3f}", fontsize=8)
        ax.set_xlabel("y (d)")
        ax.set_xlim(-b, b)
    axes[0, 0].set_ylabel("u = Δx/ΔX")
    axes[0, 0].legend(loc="lower center")
    finish_grid(fig, axes, len(names), f"{title}: α = {a:.3g}, Δτ = {dt:.3g}, φ = {pred.attrs['phi_deg']:.1f}° "
                 "(* beyond the model's u ≥ 0 limit)", outputs, cfg["dpi"])


def fig_model_widths(inp, outputs, cfg):
    """Fig. 11: the model against DEM profiles for the widths."""
    _fig_model(inp, outputs, cfg, "Model vs DEM, vertical bins (cf. Fig. 11)", "width")


def fig_model_tilts(inp, outputs, cfg):
    """Fig. 13: the model against DEM profiles for the tilts."""
    _fig_model(inp, outputs, cfg, "Model vs DEM, tilted bins (cf. Fig. 13)", "tilt_deg")


def fig_ngf_compare(inp, outputs, cfg):
    """Both theories against the DEM profiles for every width and tilt."""
    pred = open_dataset(inp["predictions"], stage="model")
    ng = open_dataset(inp["ngf"], stage="ngf")
    names = [str(s) for s in pred["scene"].values]
    order = sorted(range(len(names)), key=lambda i: (float(pred["tilt_deg"][i]) > 0,
                                                      float(pred["width"][i]),
                                                      float(pred["tilt_deg"][i])))
    order = [i for i in order if not names[i].endswith("blocked")]
    fig, axes = panels(len(order), 2.4)
    ng_names = [str(s) for s in ng["scene"].values]
    for ax, i in zip(axes.flat, order):
        y = pred["y_bin"].values[i]
        ok = np.isfinite(y)
        j = ng_names.index(names[i])
        ax.errorbar(y[ok], pred["u_dem"].values[i][ok], yerr=pred["u_dem_se"].values[i][ok],
                    fmt="o", mfc="none", ms=3, color="k", lw=0.8, label="DEM")
        ax.plot(y[ok], pred["u_model"].values[i][ok], "r-", lw=1, label="Eyring eq. 4 (2 par.)")
        ax.plot(y[ok], ng["u_ngf"].values[j][ok], "C0--", lw=1, label="NGF (3 par.)")
        w, t = float(pred["width"][i]), float(pred["tilt_deg"][i])
        ax.set_title(f"2b = {w:g}, θ = {t:g}°\nrms E {float(pred['rms_error'][i]):.3f}, "
                     f"NGF {float(ng['rms_error_ngf'][j]):.3f}", fontsize=7)
        ax.set_xlabel("y (d)")
        ax.set_xlim(-w / 2, w / 2)
    axes[0, 0].set_ylabel("u = Δx/ΔX")
    axes[0, 0].legend(loc="lower center", fontsize=6)
    finish_grid(fig, axes, len(order),
                 "Two theories on the same DEM data, both calibrated at one scene",
                 outputs, cfg["dpi"])


def fig_dtau(inp, outputs, cfg):
    """dtau fitted to each scene alone, against 2b and against the mean stress, with the
    paper's constant and the proportional law (issue 18: is dtau independent of 2b?)."""
    d = open_dataset(inp["dtau"], stage="model")
    w, t = d["width"].values, d["tilt_deg"].values
    dt, se, sig = d["dtau"].values, d["dtau_se"].values, d["sigma_mean"].values
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(7.0, 2.9))
    for ax, x, xl in ((a1, w, "bin width 2b (d)"), (a2, sig, "mean stress σ_y (ρgd)")):
        vert = t == 0
        ax.errorbar(x[vert], dt[vert], yerr=2 * se[vert], fmt="o", color="k", mfc="none",
                    capsize=3, label="vertical bins (±2 se)")
        if (~vert).any():
            ax.errorbar(x[~vert], dt[~vert], yerr=2 * se[~vert], fmt="^", color="C3",
                        mfc="none", capsize=3, label="tilted bins")
        ax.axhline(paper.DTAU, color="0.5", ls=":", lw=1, label=f"paper: Δτ = {paper.DTAU:g}")
        ax.axhline(float(d["const_dtau"]), color="C0", ls="--", lw=1,
                   label=f"one Δτ = {float(d['const_dtau']):.2f}: χ²/dof "
                   f"{float(d['const_chi2_per_dof']):.1f}")
        ax.set_xlabel(xl)
    xs = np.linspace(0, max(sig.max(), 1.0) * 1.05, 50)
    a2.plot(xs, float(d["prop_kappa"]) * xs, "C1-", lw=1,
            label=f"Δτ = {float(d['prop_kappa']):.3f} σ: χ²/dof {float(d['prop_chi2_per_dof']):.1f}")
    a1.set_ylabel("Δτ (ρgd), fitted per scene")
    top = np.nanmax(dt + 2 * se) if np.isfinite(dt + 2 * se).any() else 2.0
    top = max(min(top, 5 * np.nanmax(dt)), float(d["const_dtau"]), 0.9) * 1.15
    for ax in (a1, a2):
        ax.set_ylim(0, top)
        ax.set_xlim(left=0)
    a2.legend(fontsize=6)
    a1.legend(fontsize=6)
    fig.suptitle("Is the stress fluctuation Δτ of eq. 4 independent of the mean stress?",
                 fontsize=9)
    save(fig, outputs, cfg["dpi"])
