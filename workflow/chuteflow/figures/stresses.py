"""Figs. 8-10 and 14 and our stress studies: mean and yield stresses, the contact
network, the stress fluctuations, where cells yield, and the column along its length."""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np

from ..claims.verdicts import label
from ..core.io import open_dataset
from ..theory import model
from .common import band, open_profiles, save, scene_title, seed_mean_se, window_seeds


def fig_stress_theory(inp, outputs, cfg):
    """Fig. 8 and 14: mean shear stress and yield stress, theory and our DEM (±2 se)."""
    profs = open_profiles(inp["profiles"])
    par = open_dataset(inp["params"], stage="model")
    phi = float(par["phi_deg"])
    n = len(profs)
    fig, axes = plt.subplots(1, n, figsize=(max(3.3 * n, 4.4), 3.4), squeeze=False)
    for ax, d in zip(axes.flat, profs):
        b, tilt = float(d.attrs["half_width"]), float(d.attrs["tilt_deg"])
        yy = np.linspace(-b, b, 200)
        tau, taus = model.stresses(yy, b, tilt, phi)
        ax.plot(yy, np.abs(tau), "k-", lw=1, label="|τ|, theory (eq. 3 / eq. 8)")
        ax.plot(yy, taus, "k--", lw=1, label="yield stress τ_s, theory")
        y = d["y"].values
        band(ax, y, np.abs(d["tau"].values), d["tau_se"], color="C3", alpha=0.3)
        ax.plot(y, np.abs(d["tau"].values), "C3-", lw=1, label="|τ|, DEM")
        mu = math.tan(math.radians(phi))
        band(ax, y, mu * d["sigma_y"].values, mu * d["sigma_y_se"].values, color="C0", alpha=0.3)
        ax.plot(y, mu * d["sigma_y"].values, "C0-", lw=1, label="tan φ σ_y, DEM")
        ax.set_xlabel("y (d)")
        ax.set_ylabel("stress (ρ g d)")
        ax.set_xlim(-b, b)
        ax.set_ylim(bottom=0)
        ax.set_title(f"{scene_title(d)}; model's φ = {phi:.1f}°", fontsize=8)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=7, frameon=False)
    fig.suptitle("Shear and yield stress across the bin, theory and DEM\n"
                 "(cf. paper Figs. 8 and 14; bands: ±2 standard errors of the seeds)", fontsize=9)
    save(fig, outputs, cfg["dpi"])


def fig_force_network(inp, outputs, cfg):
    """Fig. 9: a snapshot of the contact force network in the measured band."""
    run = open_dataset(inp["run"], stage="simulate")
    s_last = int(run["contact_sample"].values.max())
    cm = run["contact_sample"].values == s_last
    rm = run["record_sample"].values == s_last
    ax_, ay_ = run["ax"].values[cm], run["ay"].values[cm]
    lx, ly = run["lx"].values[cm], run["ly"].values[cm]
    fx, fy = run["fx"].values[cm], run["fy"].values[cm]
    fn = np.abs(fx * lx + fy * ly) / np.maximum(np.hypot(lx, ly), 1e-9)
    b = float(run.attrs["half_width"])
    plate = float(run["plate_x"].values[s_last])
    h = plate - ax_
    keep = (h >= run.attrs["band_h_lo"]) & (h <= run.attrs["band_h_hi"])
    fig, ax = plt.subplots(figsize=(3.0, 3.0 * (run.attrs["band_h_hi"] - run.attrs["band_h_lo"])
                                    / (2 * b + 2) * 0.9 + 0.6))
    from matplotlib.collections import LineCollection

    x_r, y_r = run["x"].values[rm], run["y"].values[rm]
    rad = run["radius"].values[run["record_grain"].values[rm]]
    for xi, yi, ri in zip(x_r, y_r, rad):
        ax.add_patch(plt.Circle((yi, plate - xi), ri, fc="none", ec="0.75", lw=0.3))
    segs = np.stack([np.column_stack([ay_, plate - ax_]),
                     np.column_stack([ay_ - ly, plate - (ax_ - lx)])], axis=1)[keep]
    fmean = float(np.mean(fn[keep])) if keep.any() else 1.0
    lc = LineCollection(segs, linewidths=1.2 * fn[keep] / fmean, colors="k")
    ax.add_collection(lc)
    ax.set_xlim(-b - 0.6, b + 0.6)
    ax.set_ylim(run.attrs["band_h_lo"], run.attrs["band_h_hi"])
    ax.set_aspect("equal")
    ax.set_xlabel("y (d)")
    ax.set_ylabel("height above plate (d)")
    ax.set_title(f"Contact forces, 2b = {2 * b:g} (cf. Fig. 9)\nline width ∝ normal force",
                 fontsize=8)
    save(fig, outputs, cfg["dpi"])


def fig_stress_profiles(inp, outputs, cfg):
    """Fig. 10: measured tau, sigma_x, sigma_y across a vertical bin (±2 se)."""
    d = open_dataset(inp["profile"], stage="profile")
    b, tilt = float(d.attrs["half_width"]), float(d.attrs["tilt_deg"])
    y = d["y"].values
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(6.6, 3.3))
    band(a1, y, d["tau"], d["tau_se"])
    a1.plot(y, d["tau"], "k-", lw=1, label="DEM τ (band ±2 se)")
    cos = math.cos(math.radians(tilt))
    ang, ang_se = _wall_friction_angle(d)
    # eq. 8 with the measured wall friction angle phi (at theta = 0 it is eq. 3, tau = y)
    tau8 = y * cos - math.tan(math.radians(ang)) * math.sin(math.radians(tilt)) * b
    a1.plot(y, tau8, "r--", lw=1, label=("eq. 8: τ = y cos θ − tan φ sin θ b" if tilt
                                         else "eq. 8 at θ = 0 (eq. 3): τ = y"))
    a1.set_xlabel("y (d)")
    a1.set_ylabel("shear stress τ (ρ g d)")
    slope_se = cos * float(d["momentum_balance_se"]) if "momentum_balance_se" in d else math.nan
    a1.set_title(f"(a) shear stress; dτ/dy = {float(d['tau_slope']):.3f} ± {2 * slope_se:.3f}\n"
                 f"more than {float(d.attrs.get('wall_exclusion', 2)):g} d from the walls "
                 f"(expected {cos:.3g})", fontsize=8)
    step = 4   # one point a grain diameter (grid 0.25 d)
    for name, mk, lab in (("sigma_x", "s", "σ_x (along the channel)"),
                          ("sigma_y", "o", "σ_y (across the channel)")):
        a2.errorbar(y[::step], d[name].values[::step], yerr=2 * d[name + "_se"].values[::step],
                    fmt=mk, mfc="none", ms=3.5, color="k", lw=0.8, capsize=1.5, label=lab)
    a2.set_xlabel("y (d)")
    a2.set_xlim(-b - 0.5, b + 0.5)
    a2.set_ylabel("normal stress (ρ g d)")
    a2.set_ylim(bottom=0)
    h1, l1 = a1.get_legend_handles_labels()
    h2, l2 = a2.get_legend_handles_labels()
    fig.legend(h1 + h2, l1 + l2, loc="outside lower center", ncol=4, fontsize=7, frameon=False)
    a2.set_title(f"(b) normal stresses; effective wall friction\nangle "
                 f"{ang:.1f} ± {2 * ang_se:.1f}° (wall contact forces)", fontsize=8)
    a1.set_xlim(-b, b)
    fig.suptitle(f"Mean stresses across the calibration bin, {scene_title(d)} (cf. paper Fig. 10);"
                 " errors ±2 standard errors of the seeds", fontsize=8)
    save(fig, outputs, cfg["dpi"])


def _wall_friction_angle(d):
    """The profile's effective wall friction angle (mean of both walls) and its standard
    error from the windows' wall friction coefficients."""
    ang = float(d["wall_friction_angle_deg"])
    if "wall_mu_lower_window" not in d:
        return ang, math.nan
    mu_w = 0.5 * (d["wall_mu_lower_window"].values + d["wall_mu_upper_window"].values)
    mu, se = seed_mean_se(mu_w, window_seeds(d))
    return ang, math.degrees(float(se) / (1 + float(mu) ** 2))


def fig_fluctuations(inp, outputs, cfg):
    """Measured shear-stress fluctuations against the fitted dtau (±2 se everywhere)."""
    d = open_dataset(inp["profile"], stage="profile")
    par = open_dataset(inp["params"], stage="model")
    b = float(d.attrs["half_width"])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(6.6, 3.4))
    for j, ell in enumerate(d["cell_size"].values):
        band(a1, d["y"].values, d["tau_fluct_std"].values[j], d["tau_fluct_std_se"].values[j],
             color=f"C{j}", alpha=0.3)
        a1.plot(d["y"], d["tau_fluct_std"].values[j], color=f"C{j}", lw=1,
                label=f"cells {ell:g} d × {ell:g} d")
    dtau, dtau_se = float(par["dtau"]), float(par["dtau_se"]) if "dtau_se" in par else math.nan
    a1.axhspan(dtau - 2 * dtau_se, dtau + 2 * dtau_se, color="r", alpha=0.15, lw=0)
    a1.axhline(dtau, color="r", ls="--", lw=1,
               label=f"model's fitted Δτ = {dtau:.2f} ± {2 * dtau_se:.2f}")
    a1.set_yscale("log")
    plain_log_ticks(a1.yaxis)
    a1.set_xlabel("y (d)")
    a1.set_ylabel("s.d. of the cell shear stress (ρ g d)")
    a1.set_xlim(-b, b)
    a1.set_title("(a) fluctuation magnitude across the bin", fontsize=8)
    _fluctuation_pdf(a2, d)
    h1, l1 = a1.get_legend_handles_labels()
    h2, l2 = a2.get_legend_handles_labels()
    gauss = l2.index("Gaussian of unit variance")
    fig.legend(h1 + [h2[gauss]], l1 + [l2[gauss]], loc="outside lower center", ncol=3,
               fontsize=7, frameon=False)
    fig.suptitle(f"Shear-stress fluctuations of square cells, {scene_title(d)}; "
                 "errors ±2 standard errors of the seeds", fontsize=8)
    save(fig, outputs, cfg["dpi"])


def _fluctuation_pdf(ax, d, merge=3):
    """The pdf of the normalised cell deviations, `merge` of the stored bins to one, with
    its standard error from the windows' pdfs."""
    x = d["dev_bin"].values
    k = merge if len(x) % merge == 0 else 1
    xc = x.reshape(-1, k).mean(axis=1)
    per_w = d["tau_fluct_hist_window"].values               # window, cell_size, dev_bin
    per_w = per_w.reshape(*per_w.shape[:2], -1, k).mean(axis=-1)
    mean, se = seed_mean_se(per_w, window_seeds(d))
    for j, ell in enumerate(d["cell_size"].values):
        ok = mean[j] > 0
        ax.errorbar(xc[ok], mean[j][ok], yerr=2 * se[j][ok], fmt="o-", ms=2.5, lw=0.8,
                    capsize=1.5, color=f"C{j}", label=f"cells {ell:g} d × {ell:g} d")
    g = np.linspace(-5, 5, 200)
    ax.plot(g, np.exp(-g ** 2 / 2) / math.sqrt(2 * math.pi), "k:", lw=1,
            label="Gaussian of unit variance")
    ax.set_yscale("log", nonpositive="mask")
    ax.set_ylim(1e-4, 1)
    ax.set_xlabel("normalised deviation (τ_cell − mean) / s.d.")
    ax.set_ylabel("probability density")
    ax.set_title(f"(b) distribution over snapshots (bins {k * (x[1] - x[0]):.1f} wide)",
                 fontsize=8)


def plain_log_ticks(axis):
    """Log-axis ticks at 1, 2, 5 x 10^n written as plain numbers, no minor labels."""
    axis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    axis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def fig_yield(inp, outputs, cfg):
    """The picture behind eq. 4 tested directly: across each vertical bin, the fraction of
    3 d cells at yield (top) and the shear rate |du/dy| (middle), each on one scale for all
    bins; the column-wide and local parts of the cell shear-stress s.d. against the cell
    size (bottom). Everything ±2 se of the seeds."""
    profs = sorted(open_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
    n = len(profs)
    fig, axes = plt.subplots(3, max(n, 1), figsize=(2.4 * max(n, 2) + 0.4, 7.0), squeeze=False,
                             sharey="row")
    for k, d in enumerate(profs):
        _yield_columns(axes[:, k], d)
    for ax in axes[:, n:].flat:
        ax.axis("off")
    axes[0, 0].set_ylabel("fraction of cells at yield")
    axes[1, 0].set_ylabel("shear rate |du/dy| (1/d)")
    axes[2, 0].set_ylabel("s.d. of the cell shear\nstress (ρ g d)")
    axes[0, 0].set_ylim(0, 1)
    axes[1, 0].set_ylim(bottom=0)
    plain_log_ticks(axes[2, 0].yaxis)
    handles, labels = [], []
    for ax in axes[:, 0]:
        h, lab = ax.get_legend_handles_labels()
        handles, labels = handles + h, labels + lab
    fig.legend(handles, labels, loc="outside lower center", ncol=min(3, max(n, 2)), fontsize=7,
               frameon=False)
    fig.suptitle("Where the stress reaches yield, and how the fluctuations split\n"
                 "(errors ±2 standard errors of the seeds)", fontsize=9)
    save(fig, outputs, cfg["dpi"])


def _yield_columns(col, d):
    """One bin's three panels (fig_yield)."""
    top, mid, low = col
    seeds = window_seeds(d)
    y, yb = d["y"].values, d["y_bin"].values
    j = int(np.argmin(np.abs(d["cell_size"].values - 3.0)))
    ell = float(d["cell_size"].values[j])
    band(top, y, d["yield_fraction"].values[j], d["yield_fraction_se"].values[j])
    top.plot(y, d["yield_fraction"].values[j], "k-", lw=1.2,
             label=f"cells {ell:g} d × {ell:g} d with |τ| ≥ μ_wall σ_y")
    rate, rate_se = seed_mean_se(np.abs(np.gradient(d["u_window"].values, yb, axis=1)), seeds)
    mid.errorbar(yb, rate, yerr=2 * rate_se, fmt="o", ms=3, mfc="none", color="C3", lw=0.8,
                 capsize=1.5, label="|du/dy| of the binned u(y)")
    top.set_title(scene_title(d), fontsize=8)
    for ax in (top, mid):
        ax.set_xlim(yb.min() - 0.5, yb.max() + 0.5)
    mid.set_xlabel("y (d)")
    core = np.abs(y) <= float(d.attrs["half_width"]) - 1
    cells = d["cell_size"].values
    for key, style, lab in (("tau_fluct_column_std", "s-", "column-wide part (stick-slip)"),
                            ("tau_fluct_local_std", "o-", "local part")):
        m, se = seed_mean_se(d[key + "_window"].values[:, :, core].mean(axis=2), seeds)
        low.errorbar(cells, m, yerr=2 * se, fmt=style, ms=4, mfc="none", capsize=2, label=lab)
        if key == "tau_fluct_local_std":
            low.plot(cells, m[0] * cells[0] / cells, "k:", lw=0.8,
                     label="∝ 1 / cell edge (independent cells)")
    low.set_xscale("log")
    low.set_yscale("log")
    low.minorticks_off()
    low.set_xticks(cells, [f"{c:g}" for c in cells])
    low.set_xlabel("cell edge (d)")


def fig_column(inp, outputs, cfg):
    """The column along its length: sigma_x(h) plate to lid against the lid's load and the
    saturated Janssen value, and the share of each slice's weight the walls carry."""
    profs = [d for d in sorted(open_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
             if "col_sigma_x" in d]
    # the walls' share with its reported error (docs/results.md), else the profile's se
    def scene(ds):              # a lid scene and a free column of one width differ
        return (float(ds.attrs["width"]), ds.attrs.get("column"), round(float(ds.attrs["band_h_lo"])))
    fitd = {scene(f): f for f in (open_dataset(p, stage="fit") for p in inp.get("fits", []))}
    if not profs:
        return _no_column(inp, outputs, cfg)
    fig, axes = plt.subplots(2, len(profs), figsize=(2.9 * len(profs), 5.0), squeeze=False,
                             sharex="col")
    for j, d in enumerate(profs):
        h = d["h"].values
        top, low = axes[0, j], axes[1, j]
        for key, style, lab in (("col_sigma_x", "k-", "full width"),
                                ("col_sigma_x_core", "C0--", "core |y| ≤ b/2"),
                                ("col_sigma_x_outer", "C3:", "outer |y| > b/2")):
            v, se = d[key].values, d[key + "_se"].values
            top.plot(h, v, style, lw=1, label=lab)
            if key == "col_sigma_x":
                top.fill_between(h, v - 2 * se, v + 2 * se, color="0.8", lw=0)
        lid = float(d["lid_sigma_x"])
        f_band = -float(d["budget_wall"])
        inband = (h >= d.attrs["band_h_lo"]) & (h <= d.attrs["band_h_hi"])
        sat = float(np.nanmean(d["col_sigma_x"].values[inband])) / f_band
        if lid > 0:
            top.axhline(lid, color="C2", lw=0.8, ls="-.", label="lid load / 2b")
        top.axhline(sat, color="C1", lw=0.8, ls=(0, (1, 1)),
                    label="saturated Janssen ρgb/(Kμ_w) of the band")
        f, fse = d["col_wall_carried"].values, d["col_wall_carried_se"].values
        low.fill_between(h, f - 2 * fse, f + 2 * fse, color="0.85", lw=0)
        low.plot(h, f, "k-", lw=0.8)
        low.axhline(1.0, color="C1", lw=0.8)
        for ax in (top, low):
            ax.axvspan(d.attrs["band_h_lo"], d.attrs["band_h_hi"], color="C0", alpha=0.12, lw=0)
        lo, hi = d.attrs["band_h_lo"], d.attrs["band_h_hi"]
        kind = ((", free surface" if d.attrs.get("column") == "full" else ", lid scene")
                + f"\n(band h {lo:.0f}–{hi:.0f})"
                if any(q.attrs.get("column") == "full" for q in profs) else "")
        fit = fitd.get(scene(d))
        has_err = fit is not None and "budget_wall_err" in fit
        err, what = ((float(fit["budget_wall_err"]), "") if has_err
                     else (float(d["budget_wall_se"]), " (se)"))
        top.set_title(f"{label(d)}{kind}: the walls carry\n{f_band:.3f} "
                      f"± {err:.3f}{what} of the band's weight", fontsize=8)
        low.set_xlabel("height above the plate h (d)")
        low.set_ylim(0, 2)
    axes[0, 0].set_ylabel("σ_x (ρ g d)")
    axes[1, 0].set_ylabel("walls' share of\nthe slice's weight")
    handles = {}                    # every line's label once (the lid's only on lid panels)
    for ax in axes[0]:
        for hd, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, hd)
    axes[0, 0].legend(handles.values(), handles.keys(), fontsize=6, loc="lower left")
    fig.suptitle("The column from plate (h = 0) to lid or free surface (blue: the measured band; "
                 "grey: ±2 se)",
                 fontsize=8)
    save(fig, outputs, cfg["dpi"])


def _no_column(inp, outputs, cfg):
    """fig_column where no profile has the column along x: the reason, not empty axes."""
    cols = sorted({str(d.attrs.get("column")) for d in open_profiles(inp["profiles"])})
    why = ("a periodic column has no plate, lid or ends: nothing varies along x, so there is "
           "no column profile to draw (scenes.column: periodic)" if "periodic" in cols else
           "these runs did not record the column fields along x")
    fig, ax = plt.subplots(figsize=(5.0, 1.6))
    ax.axis("off")
    ax.text(0.5, 0.5, "The column along its length: not drawn.\n" + why, ha="center",
            va="center", wrap=True, fontsize=8)
    save(fig, outputs, cfg["dpi"])
