"""Figs. 11 and 13 and the theories' comparison: the model (eq. 4, 6, 9) and the nonlocal
fluidity against the DEM profiles, and the fitted dtau against 2b and the stress."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import ticker

from ..core import paper
from ..core.io import open_dataset
from ..theory import model
from .common import finish_grid, panels, save

U_LABEL = "u/V = Δx/ΔX"
DEM_LABEL = "DEM (band: ±2 standard errors)"


def _free(pred):
    return np.array([not str(n).endswith("blocked") for n in pred["scene"].values])


def _dem(ax, y, u, se, ms=3.5):
    """The DEM profile: open circles with a ±2 s.e. band."""
    ax.fill_between(y, u - 2 * se, u + 2 * se, color="0.75", lw=0, label="_band")
    ax.plot(y, u, "o", mfc="none", ms=ms, color="k", mew=0.8, label=DEM_LABEL)


def _dem_range(pred, order):
    """A u range that fits the DEM data (±2 s.e.) of the scenes drawn, and u = 0."""
    u, se = pred["u_dem"].values[order], pred["u_dem_se"].values[order]
    lo, hi = np.nanmin(u - 2 * se), np.nanmax(u + 2 * se)
    lo = min(lo, 0.0) if pred["tilt_deg"].values[order].max() > 0 else lo
    pad = 0.08 * (hi - lo)
    return lo - pad, hi + pad


def _walls(ax, b):
    """Name the two walls of a tilted bin (y = -b is the lower one, eq. 7)."""
    ax.axhline(0, color="0.3", lw=0.6)
    kw = dict(transform=ax.get_xaxis_transform(), fontsize=6.5, color="0.3", va="bottom")
    ax.text(-b, 0.01, " lower wall", ha="left", **kw)
    ax.text(b, 0.01, "upper wall ", ha="right", **kw)


def _legend(fig, ax, ncols=2):
    """One legend below the panels (none covers data); the DEM entry shows its band."""
    h, lab = ax.get_legend_handles_labels()
    band = next((c for c in ax.collections if c.get_label() == "_band"), None)
    h = [(band, x) if t == DEM_LABEL and band is not None else x for x, t in zip(h, lab)]
    fig.legend(h, lab, loc="outside lower center", ncols=ncols, fontsize=7, frameon=False)


def _model_curves(ax, pred, i, y, ok, eq):
    a, dt, phi = pred.attrs["alpha"], pred.attrs["dtau"], pred.attrs["phi_deg"]
    w, t = float(pred["width"][i]), float(pred["tilt_deg"][i])
    b = w / 2
    yy = np.linspace(-b, b, 300)
    try:
        ax.plot(yy, model.velocity_profile(yy, b, t, a, dt, phi), "r-", lw=1.1,
                label=f"eq. {eq}, our α, Δτ, φ (fitted at one scene)")
    except model.ModelError:
        pass
    ax.plot(y[ok], pred["u_model_measured_stress"].values[i][ok], "C0--", lw=1,
            label="eq. 4 with the DEM's measured stresses")
    if "u_model_paper" in pred:  # the paper's alpha, dtau, phi: the baseline
        ax.plot(y[ok], pred["u_model_paper"].values[i][ok], ":", color="0.4", lw=1.2,
                label=f"the paper's α = {pred.attrs.get('paper_alpha', paper.ALPHA):g}, "
                      f"Δτ = {pred.attrs.get('paper_dtau', paper.DTAU):g}")


def _plug_offset(ax, pred, i, y, ok):
    """Write the plug's offset, DEM minus eq. 6 over the core |y| < b/2."""
    b = float(pred["width"][i]) / 2
    core = ok & (np.abs(np.nan_to_num(y, nan=np.inf)) < b / 2)
    diff = pred["u_dem"].values[i][core] - pred["u_model"].values[i][core]
    if np.isfinite(diff).any():
        ax.text(0.5, 0.04, f"plug: DEM − model = {np.nanmean(diff):+.3f}",
                transform=ax.transAxes, ha="center", fontsize=7)


def _selection(pred, key):
    tilt, free = pred["tilt_deg"].values, _free(pred)
    if key == "width":
        keep = free & (tilt == 0)
    else:  # the tilt series: the width of the tilted bins, every tilt
        tilted_w = set(pred["width"].values[free & (tilt > 0)])
        keep = free & np.isin(pred["width"].values, list(tilted_w))
    idx = np.nonzero(keep)[0]
    return idx[np.argsort(pred[key].values[idx])]


def _no_data(outputs, cfg, title, note):
    fig, ax = plt.subplots(figsize=(4.6, 2.0))
    ax.axis("off")
    ax.text(0.5, 0.5, note, ha="center", va="center", wrap=True, fontsize=9)
    fig.suptitle(title)
    save(fig, outputs, cfg["dpi"])


def _fig_model(inp, outputs, cfg, title, key):
    pred = open_dataset(inp["predictions"], stage="model")
    order = _selection(pred, key)
    if not len(order):
        return _no_data(outputs, cfg, title, "No tilted bins in this run (the preset has no "
                        "tilts):\nnothing to compare with eq. 9.")
    # the legend takes one column beside few panels: taller panels keep them readable
    fig, axes = panels(len(order), (2.5 if key == "width" else 3.0) + 0.8 * (len(order) <= 2))
    fig.set_figwidth(max(fig.get_figwidth(), 6.4))   # room for the title and legend
    for ax, i in zip(axes.flat, order):
        y = pred["y_bin"].values[i]
        ok = np.isfinite(y)
        w, t = float(pred["width"][i]), float(pred["tilt_deg"][i])
        _dem(ax, y[ok], pred["u_dem"].values[i][ok], pred["u_dem_se"].values[i][ok])
        _model_curves(ax, pred, i, y, ok, "6" if key == "width" else "6 (θ = 0), 9")
        if key == "width":
            _plug_offset(ax, pred, i, y, ok)
        else:
            _walls(ax, w / 2)
        flag = " *" if int(pred["beyond_validity"][i]) else ""
        head = f"2b = {w:g} d" if key == "width" else f"θ = {t:g}°, 2b = {w:g} d"
        rms = float(pred["rms_error"][i])
        ax.set_title(f"{head}{flag}\nrms error of eq. {6 if t == 0 else 9}: {rms:.3f}",
                     fontsize=8)
        ax.set_xlabel("y/d")
        ax.set_xlim(-w / 2, w / 2)
    for row in axes:
        row[0].set_ylabel(U_LABEL)
    axes[0, 0].set_ylim(*_dem_range(pred, order))
    _legend(fig, axes.flat[0], ncols=2 if len(order) > 2 else 1)
    note = " (* beyond the model's u ≥ 0 limit)" if key != "width" else ""
    sep = ": " if len(order) > 2 else "\n"
    finish_grid(fig, axes, len(order), f"{title}{sep}α = {pred.attrs['alpha']:.3g}, "
                f"Δτ = {pred.attrs['dtau']:.3g} ρgd, φ = {pred.attrs['phi_deg']:.1f}°{note}",
                outputs, cfg["dpi"])


def fig_model_widths(inp, outputs, cfg):
    """Fig. 11: the model against DEM profiles for the widths."""
    _fig_model(inp, outputs, cfg, "Model vs DEM, vertical bins (cf. Fig. 11)", "width")


def fig_model_tilts(inp, outputs, cfg):
    """Fig. 13: the model against DEM profiles for the tilts."""
    _fig_model(inp, outputs, cfg, "Model vs DEM, tilted bins (cf. Fig. 13)", "tilt_deg")


def _scene_label(w, t):
    return f"2b = {w:g} d" + (f", θ = {t:g}°" if t else "")


def _ngf_measured(ng) -> bool:
    """NGF from the material's own measured mu_s and A (ngf.parameters: measured), not
    calibrated on the chute."""
    return str(ng.attrs.get("ngf_parameters", "fit")) == "measured"


def _ngf_profiles(sub, pred, ng, order):
    """One panel per scene: DEM, eq. 4 and the NGF prediction."""
    rows, cols = (len(order) + 3) // 4, min(len(order), 4)
    axes = sub.subplots(rows, cols, squeeze=False, sharey=True)
    ng_names = [str(s) for s in ng["scene"].values]
    for ax, i in zip(axes.flat, order):
        y = pred["y_bin"].values[i]
        ok = np.isfinite(y)
        j = ng_names.index(str(pred["scene"].values[i]))
        _dem(ax, y[ok], pred["u_dem"].values[i][ok], pred["u_dem_se"].values[i][ok], ms=3)
        ax.plot(y[ok], pred["u_model"].values[i][ok], "r-", lw=1.1,
                label="stress-fluctuation model, eq. 4 (2 parameters: α, Δτ)")
        ax.plot(y[ok], ng["u_ngf"].values[j][ok], "C0--", lw=1.1,
                label=("nonlocal granular fluidity (μ_s, A measured in the material; the wall "
                       "fluidity from each scene's slip)" if _ngf_measured(ng) else
                       "nonlocal granular fluidity (3 parameters: A, μ_s, wall fluidity)"))
        w, t = float(pred["width"][i]), float(pred["tilt_deg"][i])
        ax.set_title(_scene_label(w, t), fontsize=8)
        ax.set_xlabel("y/d")
        ax.set_xlim(-w / 2, w / 2)
    for row in axes:
        row[0].set_ylabel(U_LABEL)
    for ax in list(axes.flat)[len(order):]:
        ax.axis("off")
    return axes


def _ngf_errors(ax, pred, ng, order):
    """Both theories' rms errors per scene on one log axis."""
    ng_names = [str(s) for s in ng["scene"].values]
    j = [ng_names.index(str(pred["scene"].values[i])) for i in order]
    x = np.arange(len(order))
    ax.plot(x - 0.08, pred["rms_error"].values[order], "o", color="r", ms=5,
            label="stress-fluctuation model, eq. 4")
    ax.plot(x + 0.08, ng["rms_error_ngf"].values[j], "s", color="C0", mfc="none", ms=5,
            label="nonlocal granular fluidity")
    cal = [k for k, i in enumerate(order) if str(pred["scene"].values[i])
           == str(ng.attrs.get("calibration", ""))]
    for k in cal:
        ax.axvspan(k - 0.4, k + 0.4, color="0.9", lw=0,
                   label=("calibration scene of eq. 4" if _ngf_measured(ng)
                          else "calibration scene (both fitted here)"))
    ax.set_yscale("log")
    vals = np.concatenate([pred["rms_error"].values[order], ng["rms_error_ngf"].values[j]])
    vals = vals[np.isfinite(vals) & (vals > 0)]
    if vals.size:
        ax.set_ylim(vals.min() / 1.6, vals.max() * 1.6)
    ax.yaxis.set_major_locator(ticker.LogLocator(subs=(1.0, 2.0, 3.0, 5.0)))
    ax.yaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(ticker.NullFormatter())
    ax.set_xticks(x, [_scene_label(float(pred["width"][i]), float(pred["tilt_deg"][i]))
                      for i in order], fontsize=8)
    ax.set_xlim(-0.6, len(order) - 0.4)
    ax.set_ylabel("rms error of u/V")
    ax.legend(loc="upper left", fontsize=7, ncols=3, frameon=False,
              bbox_to_anchor=(0, 1.22))


def fig_ngf_compare(inp, outputs, cfg):
    """Both theories against the DEM profiles for every width and tilt."""
    pred = open_dataset(inp["predictions"], stage="model")
    ng = open_dataset(inp["ngf"], stage="ngf")
    free = _free(pred)
    order = sorted(np.nonzero(free)[0], key=lambda i: (float(pred["tilt_deg"][i]) > 0,
                                                       float(pred["width"][i]),
                                                       float(pred["tilt_deg"][i])))
    rows = (len(order) + 3) // 4
    fig = plt.figure(figsize=(2.3 * min(len(order), 4) + 0.4, 2.4 * rows + 2.3))
    top, bottom = fig.subfigures(2, 1, height_ratios=(2.4 * rows + 0.5, 1.8))
    axes = _ngf_profiles(top, pred, ng, order)
    _legend(top, axes.flat[0], ncols=1)
    _ngf_errors(bottom.subplots(), pred, ng, order)
    fig.suptitle("Two theories on the same DEM data:\neq. 4 calibrated at one scene, NGF "
                 "from the material's own μ_s and A" if _ngf_measured(ng) else
                 "Two theories on the same DEM data, both calibrated at one scene and "
                 "predicting the others")
    save(fig, outputs, cfg["dpi"])


TILT_MARKERS = "^sDvP<>"


def _dtau_x(d):
    """The x of every scene in the width column: a tilted bin drawn beside its width, shifted
    right by tilt rank so that the tilts at one width do not overlap."""
    w, t = d["width"].values.astype(float), d["tilt_deg"].values
    tilts = sorted(set(t[t > 0]))
    step = 0.025 * max(np.nanmax(w), 1.0)
    return w + np.array([(tilts.index(v) + 1) * step if v > 0 else 0.0 for v in t]), tilts


def _dtau_points(ax, x, d, var, tilts):
    """The per-scene fits (±2 s.e.): vertical bins open circles, one marker per tilt."""
    t, v, se = d["tilt_deg"].values, d[var].values, 2 * d[f"{var}_se"].values
    vert = t == 0
    ax.errorbar(x[vert], v[vert], yerr=se[vert], fmt="o", color="k", mfc="none", capsize=3,
                label="fitted to each scene alone (vertical bins), ±2 s.e.")
    for k, th in enumerate(tilts):
        m = t == th
        ax.errorbar(x[m], v[m], yerr=se[m], fmt=TILT_MARKERS[k % len(TILT_MARKERS)],
                    color=f"C{3 + k}", mfc="none", capsize=3,
                    label=f"fitted to each scene alone, tilted θ = {th:g}°")


def _dtau_laws(axes, d, xw, sig):
    """The paper's values and the two global laws in all four panels."""
    ca, cd, pa, kap = (float(d[k]) for k in ("const_alpha", "const_dtau", "prop_alpha",
                                              "prop_kappa"))
    const = (f"one α, one Δτ for all scenes (α = {ca:.3g}, Δτ = {cd:.3g} ρgd): "
             f"χ²/dof {float(d['const_chi2_per_dof']):.1f}")
    prop = (f"one α, Δτ = κ σ_y for all scenes (α = {pa:.3g}, κ = {kap:.3g}): "
            f"χ²/dof {float(d['prop_chi2_per_dof']):.1f}")
    for ax_dt, ax_a in axes.T:
        for ax, pv, cv, p_v in ((ax_dt, paper.DTAU, cd, None), (ax_a, paper.ALPHA, ca, pa)):
            ax.axhline(pv, color="0.5", ls=":", lw=1,
                       label=f"paper: α = {paper.ALPHA:g}, Δτ = {paper.DTAU:g} ρgd")
            ax.axhline(cv, color="C0", ls="--", lw=1, label=const)
            if p_v is not None:
                ax.axhline(p_v, color="C1", ls="-", lw=1, label=prop)
    xs = np.linspace(0, max(np.nanmax(sig), 1.0) * 1.05, 50)
    axes[0, 1].plot(xs, kap * xs, "C1-", lw=1, label=prop)
    vert = d["tilt_deg"].values == 0   # the law at each scene's own stress
    o = np.argsort(xw[vert])
    axes[0, 0].plot(xw[vert][o], kap * sig[vert][o], "C1-", lw=0.8, marker="x", ms=4)
    axes[0, 0].plot(xw[~vert], kap * sig[~vert], "x", color="C1", ms=4)


def _dtau_limits(axes, d, xw, sig):
    for row, var, floor in ((0, "dtau", max(paper.DTAU, float(d["const_dtau"]))),
                            (1, "alpha", max(paper.ALPHA, float(d["const_alpha"])))):
        v, se = d[var].values, 2 * d[f"{var}_se"].values
        top = np.nanmax(v + se) if np.isfinite(v + se).any() else 2.0 * floor
        top = max(min(top, 5 * np.nanmax(v)), floor) * 1.15
        for ax, x in zip(axes[row], (xw, sig)):
            ax.set_ylim(0, top)
            ax.set_xlim(0, np.nanmax(x) * 1.07)


def fig_dtau(inp, outputs, cfg):
    """alpha and dtau fitted to each scene alone, against 2b and against the mean stress,
    with the paper's values and the two global laws, each with one shared alpha: dtau
    constant and dtau proportional to the stress (is dtau independent of 2b?)."""
    d = open_dataset(inp["dtau"], stage="model")
    sig = d["sigma_mean"].values
    xw, tilts = _dtau_x(d)
    fig, axes = plt.subplots(2, 2, figsize=(7.2, 5.6), sharex="col")
    for col, x in enumerate((xw, sig)):
        _dtau_points(axes[0, col], x, d, "dtau", tilts)
        _dtau_points(axes[1, col], x, d, "alpha", tilts)
    _dtau_laws(axes, d, xw, sig)
    _dtau_limits(axes, d, xw, sig)
    axes[0, 0].set_ylabel("Δτ (ρgd)")
    axes[1, 0].set_ylabel("α of eq. 4")
    axes[1, 0].set_xlabel("bin width 2b/d" + (" (tilted bins shifted right)" if tilts else ""))
    axes[1, 1].set_xlabel("mean normal stress σ_y/ρgd away from the walls")
    h, lab = axes[0, 0].get_legend_handles_labels()
    h2, lab2 = axes[1, 0].get_legend_handles_labels()
    keep = dict(zip(lab + lab2, h + h2))
    keep = {k: keep[k] for k in sorted(keep, key=lambda k: not k.startswith("fitted"))}
    fig.legend(keep.values(), keep.keys(), loc="outside lower center", ncols=1, fontsize=7,
               frameon=False)
    fig.suptitle("Is the stress fluctuation Δτ of eq. 4 independent of the width and the "
                 "mean stress?", fontsize=9)
    save(fig, outputs, cfg["dpi"])
