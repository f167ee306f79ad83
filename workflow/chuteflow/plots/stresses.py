"""Figs. 8-10 and 14 and our stress studies: mean and yield stresses, the contact
network, the stress fluctuations, where cells yield, and the column along its length."""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np

from .. import model
from ..io import open_dataset
from ..verdicts import label
from .common import open_profiles, save


def fig_stress_theory(inp, outputs, cfg):
    """Fig. 8 and 14: mean shear stress and yield stress, theory and our DEM."""
    profs = open_profiles(inp["profiles"])
    par = open_dataset(inp["params"], stage="model")
    phi = float(par["phi_deg"])
    fig, axes = plt.subplots(1, len(profs), figsize=(3.2 * len(profs), 2.8), squeeze=False)
    for ax, d in zip(axes.flat, profs):
        b, tilt = float(d.attrs["half_width"]), float(d.attrs["tilt_deg"])
        yy = np.linspace(-b, b, 200)
        tau, taus = model.stresses(yy, b, tilt, phi)
        ax.plot(yy, np.abs(tau), "k-", lw=1, label="|τ| theory (eq. 3/8)")
        ax.plot(yy, taus, "k--", lw=1, label="τ_s theory")
        y = d["y"].values
        ax.plot(y, np.abs(d["tau"].values), "C3-", lw=1, label="|τ| DEM")
        ax.plot(y, math.tan(math.radians(phi)) * d["sigma_y"].values, "C0-", lw=1,
                label="tan φ σ_y DEM")
        ax.set_xlabel("y (d)")
        ax.set_ylabel("stress (ρ g d)")
        ax.set_xlim(-b, b)
        ax.set_ylim(bottom=0)
        ax.set_title(f"{label(d)}, φ = {phi:.1f}°")
        ax.legend(fontsize=6)
    fig.suptitle("Shear and yield stress across the bin (cf. paper Figs. 8 and 14)")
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
    """Fig. 10: measured tau, sigma_x, sigma_y across a vertical bin."""
    d = open_dataset(inp["profile"], stage="profile")
    b = float(d.attrs["half_width"])
    y = d["y"].values
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(6.0, 2.8))
    a1.fill_between(y, d["tau"] - 2 * d["tau_se"], d["tau"] + 2 * d["tau_se"], color="0.8", lw=0)
    a1.plot(y, d["tau"], "k-", lw=1, label="DEM τ")
    a1.plot(y, y * math.cos(math.radians(float(d.attrs["tilt_deg"]))), "r--", lw=1,
            label="eq. 3: τ = y")
    a1.set_xlabel("y (d)")
    a1.set_ylabel("τ (ρ g d)")
    a1.legend()
    a1.set_title(f"(a) shear stress; dτ/dy = {float(d['tau_slope']):.3f} away from walls",
                 fontsize=8)
    for name, mk in (("sigma_x", "s"), ("sigma_y", "o")):
        a2.plot(y[::4], d[name].values[::4], mk, mfc="none", ms=3.5, color="k",
                label={"sigma_x": "σ_x", "sigma_y": "σ_y"}[name])
    a2.set_xlabel("y (d)")
    a2.set_ylabel("normal stress (ρ g d)")
    a2.set_ylim(bottom=0)
    a2.legend()
    a2.set_title(f"(b) normal stresses; wall friction {float(d['wall_friction_angle_deg']):.1f}°",
                 fontsize=8)
    for a in (a1, a2):
        a.set_xlim(-b, b)
    fig.suptitle(f"Mean stresses, {label(d)} (cf. paper Fig. 10)")
    save(fig, outputs, cfg["dpi"])


def fig_fluctuations(inp, outputs, cfg):
    """Measured shear-stress fluctuations against the fitted dtau."""
    d = open_dataset(inp["profile"], stage="profile")
    par = open_dataset(inp["params"], stage="model")
    b = float(d.attrs["half_width"])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(6.2, 2.8))
    for j, ell in enumerate(d["cell_size"].values):
        a1.plot(d["y"], d["tau_fluct_std"].values[j], lw=1, label=f"cells {ell:g} d")
        a2.plot(d["dev_bin"], d["tau_fluct_hist"].values[j], lw=1, label=f"cells {ell:g} d")
    a1.axhline(float(par["dtau"]), color="r", ls="--", lw=1,
               label=f"fitted Δτ = {float(par['dtau']):.2f}")
    a1.set_yscale("log")
    a1.set_xlabel("y (d)")
    a1.set_ylabel("std of cell shear stress (ρ g d)")
    a1.set_xlim(-b, b)
    a1.legend(fontsize=6, loc="upper right", ncol=2)
    a1.set_title("(a) fluctuation magnitude across the bin", fontsize=8)
    g = np.linspace(-5, 5, 200)
    a2.plot(g, np.exp(-g ** 2 / 2) / math.sqrt(2 * math.pi), "k:", lw=1, label="Gaussian")
    a2.set_yscale("log")
    a2.set_ylim(1e-4, 1)
    a2.set_xlabel("(τ_cell − ⟨τ⟩)/std")
    a2.set_ylabel("pdf")
    a2.legend(fontsize=6)
    a2.set_title("(b) distribution (snapshots)", fontsize=8)
    fig.suptitle(f"Stress fluctuations, {label(d)}")
    save(fig, outputs, cfg["dpi"])


def fig_yield(inp, outputs, cfg):
    """The picture behind eq. 4 tested directly: fraction of 3-d cells at yield across the
    bin beside the shear rate |du/dy| (top), and the column-wide and local parts of the
    cell shear-stress std against the cell size (bottom)."""
    profs = sorted(open_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
    n = len(profs)
    fig, axes = plt.subplots(2, n, figsize=(2.4 * n, 4.6), squeeze=False)
    for k, d in enumerate(profs):
        ax, ax2 = axes[0, k], axes[1, k]
        j = int(np.argmin(np.abs(d["cell_size"].values - 3.0)))
        yb, u = d["y_bin"].values, d["u"].values
        ax.plot(d["y"].values, d["yield_fraction"].values[j], "k-", lw=1.2,
                label="cells at yield")
        tw = ax.twinx()
        tw.plot(yb, np.abs(np.gradient(u, yb)), "C3o", ms=3, mfc="none", label="|du/dy|")
        tw.tick_params(axis="y", colors="C3")
        tw.set_ylim(bottom=0)
        if k == n - 1:
            tw.set_ylabel("|du/dy| (1/d)", color="C3")
        ax.set_ylim(0, 1)
        ax.set_xlabel("y (d)")
        ax.set_title(label(d), fontsize=8)
        core = np.abs(d["y"].values) <= float(d.attrs["half_width"]) - 1
        cells = d["cell_size"].values
        for key, style, lab in (("tau_fluct_column_std", "s-", "column-wide"),
                                ("tau_fluct_local_std", "o-", "local")):
            ax2.loglog(cells, [np.mean(d[key].values[i][core]) for i in range(len(cells))],
                       style, ms=4, mfc="none", label=lab)
        ref = np.mean(d["tau_fluct_local_std"].values[0][core])
        ax2.loglog(cells, ref * cells[0] / cells, "k:", lw=0.8, label="∝ 1/l")
        ax2.set_xlabel("cell size l (d)")
        ax2.minorticks_off()
        ax2.set_xticks(cells, [f"{c:g}" for c in cells])
        ax2.yaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
        ax2.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    axes[0, 0].set_ylabel("fraction of 3-d cells at yield")
    axes[1, 0].set_ylabel("std of cell τ (ρgd)")
    axes[0, 0].legend(loc="upper center", fontsize=6)
    axes[1, 0].legend(fontsize=6)
    fig.suptitle("Where the stress reaches yield, and how the fluctuations split", fontsize=9)
    save(fig, outputs, cfg["dpi"])


def fig_column(inp, outputs, cfg):
    """The column along its length: sigma_x(h) plate to lid against the lid's load and the
    saturated Janssen value, and the share of each slice's weight the walls carry."""
    profs = [d for d in sorted(open_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
             if "col_sigma_x" in d]
    n = max(len(profs), 1)
    fig, axes = plt.subplots(2, n, figsize=(2.6 * n, 4.6), squeeze=False, sharex="col")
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
        top.set_title(f"{label(d)}: band walls carry {f_band:.3f} "
                      f"± {float(d['budget_wall_se']):.3f}", fontsize=8)
        low.set_xlabel("height above the plate h (d)")
        low.set_ylim(0, 2)
    axes[0, 0].set_ylabel("σ_x (ρ g d)")
    axes[1, 0].set_ylabel("walls' share of\nthe slice's weight")
    axes[0, 0].legend(fontsize=6, loc="lower left")
    fig.suptitle("The column from plate (h = 0) to lid (blue: the measured band; grey: ±2 se)",
                 fontsize=8)
    save(fig, outputs, cfg["dpi"])
