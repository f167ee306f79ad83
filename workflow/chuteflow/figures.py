"""Figures in the paper's form (and of our studies); each reads only netCDF results.
The claims table is chuteflow.claims."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np

from . import claims, model, paper
from . import fits as fitmod
from .io import atomic_path, open_dataset

plt.rcParams.update({"font.size": 9, "axes.labelsize": 9, "legend.fontsize": 7,
                     "figure.constrained_layout.use": True})


def _save(fig, outputs, dpi):
    for out in outputs:
        with atomic_path(out) as tmp:
            fig.savefig(tmp, dpi=dpi)
    plt.close(fig)


def _profiles(paths):
    return [open_dataset(p, stage="profile") for p in paths]


def _finish_grid(fig, axes, n_used, title, outputs, dpi):
    """Blank the unused panels of a grid, title it, save it."""
    for ax in list(axes.flat)[n_used:]:
        ax.axis("off")
    fig.suptitle(title)
    _save(fig, outputs, dpi)


def _panels(n, height=2.4):
    """A grid of n panels sharing the y axis, at most 4 to a row."""
    rows, cols = _grid(n)
    return plt.subplots(rows, cols, figsize=(2.3 * cols, height * rows), squeeze=False,
                        sharey=True)


def _grid(n):
    n = max(n, 1)   # a preset without such scenes (e.g. no tilts) still gets a figure
    cols = min(n, 4)
    rows = int(math.ceil(n / cols))
    return rows, cols


def fig_velocity(inp, outputs, cfg):
    """Fig. 5: velocity profiles with the plug-parabola fits: beta per wall where the fit is
    per wall, its reported error, and the misfit (chi2/dof against the noise)."""
    profs = sorted(_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
    fitd = {float(f.attrs["width"]): f for f in (open_dataset(p, stage="fit") for p in inp["fits"])}
    fig, axes = _panels(len(profs), 2.4)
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
        ax.set_title(claims.label(d) + f" ({n} seeds)" + ("" if int(d["flux_check"])
                                                          else " UNSTEADY"))
        ax.set_xlabel("y (d)")
        ax.set_xlim(-b, b)
        ax.set_ylim(0, 1.35)
        ax.legend(loc="lower center", fontsize=6, framealpha=0.9)
    for ax in axes[:, 0]:
        ax.set_ylabel("u = Δx/ΔX")
    _finish_grid(fig, axes, len(profs), "Velocity profiles in vertical bins (cf. paper Fig. 5)",
                 outputs, cfg["dpi"])


def fig_beta(inp, outputs, cfg):
    """Fig. 6: shear-zone thickness against bin width; both series with the same kind of
    interval (±2 reported standard errors, which cover another realisation), the full
    column beside the lid scene where it was run, and the rotation-blocked point."""
    d = open_dataset(inp["beta"], stage="fit")
    w = d["width"].values
    beta = d["beta"].values
    err = d["beta_err"].values if "beta_err" in d else d["beta_se"].values
    fig, ax = plt.subplots(figsize=(4.2, 3.1))
    n = d["n_seeds"].values if "n_seeds" in d else np.full(len(w), np.nan)
    ax.errorbar(w, beta, yerr=2 * err, fmt="o", color="k", mfc="none", capsize=3,
                label=f"β, plug-parabola fit, lid scene ({int(np.nanmin(n))} seeds)"
                if np.isfinite(n).all() else "β, plug-parabola fit, lid scene")
    # shape-free layer widths (no profile shape assumed): a parabolic layer of thickness
    # beta has delta_10 = 0.68 beta, so delta_10 / 0.68 is on beta's scale
    if "delta_10" in d:
        scale = 1.0 - math.sqrt(0.1)
        e10 = d["delta_10_err"].values if "delta_10_err" in d else d["delta_10_se"].values
        ax.errorbar(w + 0.8, d["delta_10"].values / scale, yerr=2 * e10 / scale,
                    fmt="s", color="C3", mfc="none", ms=4, capsize=2,
                    label="δ₁₀ / 0.68, shape-free")
    for extra, style, lab in ((inp.get("full"), dict(fmt="D", color="C2", ms=5),
                               "β, free-surface column"),
                              (inp.get("blocked"), dict(fmt="^", color="C4", ms=5),
                               "β, rotation blocked")):
        for path in ([extra] if isinstance(extra, str) else (extra or [])):
            f = open_dataset(path, stage="fit")
            e = float(f["beta_err"]) if "beta_err" in f else float(f["beta_se"])
            ax.errorbar(float(f.attrs["width"]) - 0.8, float(f["beta"]), yerr=2 * e,
                        mfc="none", capsize=2, label=lab, **style)
            lab = None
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
    ax.legend(loc="lower right", fontsize=6)
    ax.set_title("β against 2b (cf. paper Fig. 6); bars: ±2 standard errors", fontsize=8)
    _save(fig, outputs, cfg["dpi"])


def fig_concentration(inp, outputs, cfg):
    """Fig. 7: concentration profiles (the experiment's 1.5 d sliding box)."""
    profs = sorted(_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
    fig, axes = _panels(len(profs), 2.3)
    for ax, d in zip(axes.flat, profs):
        b = float(d.attrs["half_width"])
        y = d["y"].values
        c, se = d["C"].values, d["C_se"].values
        ax.fill_between(y, c - 2 * se, c + 2 * se, color="0.8", lw=0)
        ax.plot(y, c, "k-", lw=1, label="box 1.5 d")
        ax.plot(y, d["C_kernel"].values, "C0--", lw=0.8, label="kernel")
        ax.set_xlim(-b, b)
        ax.set_title(claims.label(d))
        ax.set_xlabel("y (d)")
    axes[0, 0].set_ylabel("concentration C")
    axes[0, 0].legend(loc="lower center")
    _finish_grid(fig, axes, len(profs), "Concentration profiles (cf. paper Fig. 7)", outputs, cfg["dpi"])


def fig_stress_theory(inp, outputs, cfg):
    """Fig. 8 and 14: mean shear stress and yield stress, theory and our DEM."""
    profs = _profiles(inp["profiles"])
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
        ax.set_title(f"{claims.label(d)}, φ = {phi:.1f}°")
        ax.legend(fontsize=6)
    fig.suptitle("Shear and yield stress across the bin (cf. paper Figs. 8 and 14)")
    _save(fig, outputs, cfg["dpi"])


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
    _save(fig, outputs, cfg["dpi"])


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
    fig.suptitle(f"Mean stresses, {claims.label(d)} (cf. paper Fig. 10)")
    _save(fig, outputs, cfg["dpi"])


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
    fig, axes = _panels(len(names), 2.4)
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
    _finish_grid(fig, axes, len(names), f"{title}: α = {a:.3g}, Δτ = {dt:.3g}, φ = {pred.attrs['phi_deg']:.1f}° "
                 "(* beyond the model's u ≥ 0 limit)", outputs, cfg["dpi"])


def fig_model_widths(inp, outputs, cfg):
    """Fig. 11: the model against DEM profiles for the widths."""
    _fig_model(inp, outputs, cfg, "Model vs DEM, vertical bins (cf. Fig. 11)", "width")


def fig_model_tilts(inp, outputs, cfg):
    """Fig. 13: the model against DEM profiles for the tilts."""
    _fig_model(inp, outputs, cfg, "Model vs DEM, tilted bins (cf. Fig. 13)", "tilt_deg")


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
    _save(fig, outputs, cfg["dpi"])


def fig_yield(inp, outputs, cfg):
    """The picture behind eq. 4 tested directly: fraction of 3-d cells at yield across the
    bin beside the shear rate |du/dy| (top), and the column-wide and local parts of the
    cell shear-stress std against the cell size (bottom)."""
    profs = sorted(_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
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
        ax.set_title(claims.label(d), fontsize=8)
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
    _save(fig, outputs, cfg["dpi"])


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
    fig.suptitle(f"Stress fluctuations, {claims.label(d)}")
    _save(fig, outputs, cfg["dpi"])


def fig_ngf_compare(inp, outputs, cfg):
    """Both theories against the DEM profiles for every width and tilt."""
    pred = open_dataset(inp["predictions"], stage="model")
    ng = open_dataset(inp["ngf"], stage="ngf")
    names = [str(s) for s in pred["scene"].values]
    order = sorted(range(len(names)), key=lambda i: (float(pred["tilt_deg"][i]) > 0,
                                                      float(pred["width"][i]),
                                                      float(pred["tilt_deg"][i])))
    order = [i for i in order if not names[i].endswith("blocked")]
    fig, axes = _panels(len(order), 2.4)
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
    _finish_grid(fig, axes, len(order),
                 "Two theories on the same DEM data, both calibrated at one scene",
                 outputs, cfg["dpi"])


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
    _save(fig, outputs, cfg["dpi"])


def fig_column(inp, outputs, cfg):
    """The column along its length: sigma_x(h) plate to lid against the lid's load and the
    saturated Janssen value, and the share of each slice's weight the walls carry."""
    profs = [d for d in sorted(_profiles(inp["profiles"]), key=lambda d: d.attrs["width"])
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
        top.set_title(f"{claims.label(d)}: band walls carry {f_band:.3f} "
                      f"± {float(d['budget_wall_se']):.3f}", fontsize=8)
        low.set_xlabel("height above the plate h (d)")
        low.set_ylim(0, 2)
    axes[0, 0].set_ylabel("σ_x (ρ g d)")
    axes[1, 0].set_ylabel("walls' share of\nthe slice's weight")
    axes[0, 0].legend(fontsize=6, loc="lower left")
    fig.suptitle("The column from plate (h = 0) to lid (blue: the measured band; grey: ±2 se)",
                 fontsize=8)
    _save(fig, outputs, cfg["dpi"])


FIGURES = {
    "fig_column": fig_column,
    "fig05_velocity": fig_velocity, "fig06_beta": fig_beta,
    "fig07_concentration": fig_concentration, "fig08_14_stress_theory": fig_stress_theory,
    "fig09_force_network": fig_force_network, "fig10_stress_profiles": fig_stress_profiles,
    "fig11_model_widths": fig_model_widths, "fig13_model_tilts": fig_model_tilts,
    "fig_fluctuations": fig_fluctuations, "fig_ngf_compare": fig_ngf_compare,
    "fig_tradeoff": fig_tradeoff, "fig_dtau": fig_dtau, "fig_yield": fig_yield,
    "claims": claims.make,
}


def make(name, inputs, outputs, cfg):
    fig_cfg = cfg.get("figures", cfg)
    FIGURES[name](inputs, outputs, fig_cfg)
