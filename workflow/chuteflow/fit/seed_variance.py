"""Errors that cover another realisation: the seed-level variance and the split-half test.

Windows of one run share slow structures (wall-layer arrangements, asymmetric plugs), so a
run of few seeds understates its error, and a bootstrap over 2 seeds (3 distinct seed
resamples) cannot see the seed level at all.  From a study of many seeds per width (the
widths campaign) this module measures, per quantity q and width,

    V_b     the variance between the per-seed values q_s (each from that seed's m windows)
    sigma_w the window level: sqrt(m) x the jackknife standard error of q_s over the seed's
            own windows, pooled over seeds (fits of single noisy windows would overstate it)
    sigma_s the seed level: sigma_s^2 = max(0, V_b - sigma_w^2 / m)

with their degrees of freedom, and gives any run of n seeds x m windows the standard error
that variance implies, sqrt((sigma_s^2 + sigma_w^2 / m) / n); the fit stage reports the
larger of it and the bootstrap's.  The split-half test fits two disjoint halves of a
campaign's seeds and asks that they agree within their stated errors (|z| <= 2).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..core.shearzone import FitError, fit_shear_zone
from ..core.stats import seed_se
from ..profile.balance import window_balance
from . import fits

# quantities with a seed-level variance: from the shear-zone fit and from the profile
FIT_QUANTITIES = ("beta", "delta_10", "delta_e", "u_wall", "u_inf")
# budget_wall: the (signed) share of the band's weight its walls carry, from its contacts
PROFILE_QUANTITIES = ("momentum_balance", "budget_wall")
QUANTITIES = FIT_QUANTITIES + PROFILE_QUANTITIES


def _fit_values(y, u, b, se, symmetric) -> dict:
    try:
        r = fit_shear_zone(y, u, b, se, symmetric)
    except FitError:
        return {k: math.nan for k in FIT_QUANTITIES}
    r.update(fits.defect_widths(y, u, b, symmetric))
    r["u_wall"] = 0.5 * (r["u_wall_lower"] + r["u_wall_upper"])
    return {k: float(r[k]) for k in FIT_QUANTITIES}


def per_seed_values(prof: xr.Dataset, p_fit: dict, wall_exclusion: float,
                    jackknife: bool = True) -> dict:
    """Per seed: the quantities of its own window-mean profile and, with `jackknife`, of its
    delete-one window means (all fitted with the group's pooled errors, so that seeds differ
    by data only); the fit stage needs only the former."""
    y = prof["y_bin"].values
    b = float(prof.attrs["half_width"])
    symmetric = float(prof.attrs["tilt_deg"]) == 0.0
    U = prof["u_window"].values
    se, _ = fits.fit_errors(y, U, b, symmetric, p_fit.get("weighting", fits.DEFAULT_WEIGHTING),
                            p_fit.get("smooth_bins", 5))
    seeds = prof["seed"].values
    mb = window_balance(prof, wall_exclusion)
    bw = (prof["budget_wall_window"].values if "budget_wall_window" in prof
          else np.full(len(seeds), np.nan))   # profiles from before the band's budget
    out = {"seed": [], "n_windows": [], **{q: [] for q in QUANTITIES},
           **{q + "_windows": [] for q in QUANTITIES}}
    for s in np.unique(seeds):
        rows = np.nonzero(seeds == s)[0]
        vals = _fit_values(y, np.nanmean(U[rows], axis=0), b, se, symmetric)
        # delete-one means of the seed's windows (the jackknife of seed_variance)
        win = [_fit_values(y, np.nanmean(U[np.delete(rows, i)], axis=0), b, se, symmetric)
               for i in range(len(rows))] if jackknife and len(rows) >= 2 else []
        out["seed"].append(int(s))
        out["n_windows"].append(len(rows))
        for q in FIT_QUANTITIES:
            out[q].append(vals[q])
            out[q + "_windows"].append([w[q] for w in win])
        for q, per_window in (("momentum_balance", mb), ("budget_wall", bw)):
            out[q].append(float(np.mean(per_window[rows])))
            out[q + "_windows"].append([float(np.mean(np.delete(per_window[rows], i)))
                                        for i in range(len(rows))])
    return out


def seed_variance(values: dict) -> dict:
    """sigma_s, sigma_w and V_b per quantity, with their degrees of freedom."""
    n = len(values["seed"])
    m = float(np.mean(values["n_windows"]))
    res = {"n_seeds": n, "n_windows_per_seed": m}
    for q in QUANTITIES:
        per_seed = np.array(values[q], float)
        ok = np.isfinite(per_seed)
        vb = float(np.var(per_seed[ok], ddof=1)) if ok.sum() >= 2 else math.nan
        # jackknife variance of each seed's value from its delete-one means, times m:
        # the variance of one window's contribution (pooled over seeds)
        within = [np.array(w, float) for w in values[q + "_windows"]]
        within = [w[np.isfinite(w)] for w in within]
        within = [w for w in within if len(w) >= 2]
        dof_w = int(sum(len(w) - 1 for w in within))
        jk = [(len(w) - 1) / len(w) * np.sum((w - w.mean()) ** 2) * len(w) for w in within]
        sw2 = float(np.mean(jk)) if jk else math.nan
        ss2 = max(0.0, vb - sw2 / m) if np.isfinite(vb) and np.isfinite(sw2) else math.nan
        res[q] = {"mean": float(np.nanmean(per_seed)), "between_var": vb,
                  "sigma_s": math.sqrt(ss2) if np.isfinite(ss2) else math.nan,
                  "sigma_w": math.sqrt(sw2) if np.isfinite(sw2) else math.nan,
                  "dof_between": int(ok.sum()) - 1, "dof_within": dof_w,
                  "se": math.sqrt(vb / ok.sum()) if np.isfinite(vb) else math.nan}
    return res


def implied_se(sigma_s: float, sigma_w: float, n_seeds: int, n_windows: float) -> float:
    """Standard error of a mean over n seeds of m windows each, from the variance model."""
    if not (np.isfinite(sigma_s) and np.isfinite(sigma_w)) or n_seeds < 1 or n_windows < 1:
        return math.nan
    return math.sqrt((sigma_s ** 2 + sigma_w ** 2 / n_windows) / n_seeds)


def variance_dataset(by_width: dict, provenance_note: str) -> xr.Dataset:
    """The seed-level variance per width and quantity, as a dataset (the file the fit
    stage reads through fit.seed_variance)."""
    from ..core.io import var

    widths = np.array(sorted(by_width), float)
    data = {"n_seeds": var(np.array([by_width[w]["n_seeds"] for w in widths], np.int32),
                           ("width",), "1", "seeds of the study"),
            "n_windows_per_seed": var(np.array([by_width[w]["n_windows_per_seed"]
                                                for w in widths]), ("width",), "1",
                                      "mean measured windows per seed")}
    for q in QUANTITIES:
        unit = "1" if q in ("u_wall", "u_inf") + PROFILE_QUANTITIES else "d"
        for key, long_name in (("mean", "mean of the per-seed values"),
                               ("sigma_s", "seed-level standard deviation (beyond windows)"),
                               ("sigma_w", "single-window standard deviation within a seed"),
                               ("se", "standard error of the study's mean (between seeds)")):
            data[f"{q}_{key}"] = var(np.array([by_width[w][q][key] for w in widths]),
                                     ("width",), unit, f"{q}: {long_name}")
        for key in ("dof_between", "dof_within"):
            data[f"{q}_{key}"] = var(np.array([by_width[w][q][key] for w in widths], np.int32),
                                     ("width",), "1", f"{q}: degrees of freedom ({key[4:]})")
    return xr.Dataset(data, coords={"width": var(widths, ("width",), "d", "bin width 2b")},
                      attrs={"title": "seed-level variance per width (chuteflow.fit.seed_variance)",
                             "study": provenance_note})


def model_se_for(var_ds: xr.Dataset | None, width: float, q: str, n_seeds: int,
                 n_windows: float) -> float:
    """The error the seed-level variance implies for (width, quantity); NaN if the study
    has no such width."""
    if var_ds is None or f"{q}_sigma_s" not in var_ds:   # (a file from before q had one)
        return math.nan
    w = var_ds["width"].values
    i = np.nonzero(np.isclose(w, width))[0]
    if not len(i):
        return math.nan
    return implied_se(float(var_ds[f"{q}_sigma_s"].values[i[0]]),
                      float(var_ds[f"{q}_sigma_w"].values[i[0]]), n_seeds, n_windows)


def select_seeds(prof: xr.Dataset, seeds) -> xr.Dataset:
    """The profile restricted to some of its seeds (window-level variables only are valid)."""
    keep = np.isin(prof["seed"].values, list(seeds))
    if not keep.any():
        raise ValueError(f"none of seeds {list(seeds)} in the profile (has "
                         f"{sorted(set(prof['seed'].values.tolist()))})")
    return prof.isel(window=np.nonzero(keep)[0])


def half_summary(prof: xr.Dataset, seeds, p_fit: dict, wall_exclusion: float,
                 var_ds: xr.Dataset | None) -> dict:
    """beta, delta_10 and the momentum balance of one half of the seeds, each with its
    error: the larger of the bootstrap's and the seed-variance model's."""
    sub = select_seeds(prof, seeds)
    r = fits.fit_profile(sub, p_fit)
    n = len(np.unique(sub["seed"].values))
    m = sub.sizes["window"] / n
    b = float(prof.attrs["half_width"])
    mb = window_balance(sub, wall_exclusion)
    mb_se = float(seed_se(mb, sub["seed"].values)[0])
    out = {"n_seeds": n, "n_windows": int(sub.sizes["window"])}
    for q, val, se in (("beta", r["beta"], r["beta_se"]), ("delta_10", r["delta_10"],
                                                            r["delta_10_se"]),
                       ("momentum_balance", float(np.mean(mb)), mb_se)):
        model = model_se_for(var_ds, 2 * b, q, n, m)
        out[q] = val
        out[q + "_se"] = float(np.nanmax([se, model]))
    return out


def split_half(prof: xr.Dataset, halves, p_fit: dict, wall_exclusion: float,
               var_ds: xr.Dataset | None) -> dict:
    """Both halves and the z of their difference per quantity."""
    a = half_summary(prof, halves[0], p_fit, wall_exclusion, var_ds)
    b = half_summary(prof, halves[1], p_fit, wall_exclusion, var_ds)
    z = {q: (a[q] - b[q]) / math.hypot(a[q + "_se"], b[q + "_se"])
         for q in ("beta", "delta_10", "momentum_balance")}
    return {"a": a, "b": b, "z": z, "agree": all(abs(v) <= 2.0 for v in z.values())}


# --- the commands (python -m chuteflow seed-variance / realisation-check) ---------------
def _load_profiles(paths):
    from ..core.io import open_dataset

    profs = [open_dataset(p, stage="profile", require=("u_window", "seed", "tau_window"))
             for p in paths]
    return sorted(profs, key=lambda d: float(d.attrs["width"]))


def write_seed_variance(profile_paths, p_fit: dict, out_path: str) -> xr.Dataset:
    """The seed-level variance of a multi-seed study's profiles, written to out_path."""
    from ..core.io import provenance, write_dataset

    by_width = {}
    for prof in _load_profiles(profile_paths):
        vals = per_seed_values(prof, p_fit, float(prof.attrs.get("wall_exclusion", 2.0)))
        if len(vals["seed"]) < 3:
            raise ValueError(f"{prof.attrs['title']}: {len(vals['seed'])} seeds; a seed-level "
                             "variance needs at least 3 (the widths campaign has 8)")
        by_width[float(prof.attrs["width"])] = seed_variance(vals)
    ds = variance_dataset(by_width, ", ".join(map(str, profile_paths)))
    ds.attrs.update(provenance("fit", {"fit": p_fit}, 0.0,
                               profiles=[str(p) for p in profile_paths]))
    write_dataset(ds, out_path)
    return ds


def seed_halves(seeds) -> list[list[int]]:
    """A profile's seeds in two disjoint halves of equal size, lower and upper (an odd seed
    out goes to the upper half)."""
    s = sorted({int(x) for x in np.asarray(seeds).tolist()})
    if len(s) < 2:
        raise ValueError(f"a split-half test needs >= 2 seeds, the profile has {s}")
    return [s[:len(s) // 2], s[len(s) // 2:]]


def _seed_list(seeds) -> str:
    s = sorted(seeds)
    return (f"{s[0]}-{s[-1]}" if len(s) > 2 and s == list(range(s[0], s[-1] + 1))
            else ",".join(map(str, s)))


def all_splits(prof: xr.Dataset, p_fit: dict, var_ds: xr.Dataset | None,
               max_seeds: int = 8) -> dict:
    """Every balanced split of a profile's first `max_seeds` seeds into two halves (35 for 8
    seeds), beta and delta_10 of each half's window-mean profile (central fits, no
    bootstrap) and z = (a - b) / (sqrt(2) x the variance model's error for a half): with
    errors that cover another realisation, rms z ~ 1 and |z| > 2 in ~5% of splits (the
    splits share seeds, so the count is not binomial).  The model was estimated from these
    seeds: this checks the model's form (seed plus window level), not an independent
    calibration."""
    import itertools

    y, U = prof["y_bin"].values, prof["u_window"].values
    b = float(prof.attrs["half_width"])
    symmetric = float(prof.attrs["tilt_deg"]) == 0.0
    seeds_all = prof["seed"].values
    seeds = sorted(set(seeds_all.tolist()))[:max_seeds]
    n = len(seeds) // 2
    m = float(np.mean([np.sum(seeds_all == s) for s in seeds]))
    se, _ = fits.fit_errors(y, U, b, symmetric, p_fit.get("weighting", fits.DEFAULT_WEIGHTING),
                            p_fit.get("smooth_bins", 5))
    z = {"beta": [], "delta_10": []}
    for half in itertools.combinations(seeds[1:], n - 1):
        a = [seeds[0], *half]
        other = [s for s in seeds if s not in a][:n]
        va, vb = (_fit_values(y, np.nanmean(U[np.isin(seeds_all, h)], axis=0), b, se,
                              symmetric) for h in (a, other))
        for q, zq in z.items():
            zq.append((va[q] - vb[q]) / (math.sqrt(2) * model_se_for(var_ds, 2 * b, q, n, m)))
    return {q: np.array(v) for q, v in z.items()}


def difference_se(se_a: float, se_b: float, nested: bool) -> float:
    """Standard error of a - b: independent estimates add in quadrature; when a's data are a
    subset of b's (a few-seed preset made of the first windows of a campaign's runs), they
    share b's part, Var(a - b) = se_a^2 - se_b^2 (for means; floored at se_a^2 / 4 where the
    two errors come from different models)."""
    if not nested:
        return math.hypot(se_a, se_b)
    return math.sqrt(max(se_a ** 2 - se_b ** 2, 0.25 * se_a ** 2))


def _all_splits_table(profile_paths, p_fit: dict, var_ds) -> str:
    """Markdown: rms z of every balanced split per width (all_splits)."""
    rows = [("| 2b | splits | rms z(beta) | splits with abs(z) > 2 | rms z(delta_10) | "
             "splits with abs(z) > 2 |"), "|---|---|---|---|---|---|"]
    for prof in _load_profiles(profile_paths):
        if len(set(prof["seed"].values.tolist())) < 4:
            continue
        zz = all_splits(prof, p_fit, var_ds)
        rows.append(f"| {float(prof.attrs['width']):g} | {len(zz['beta'])} | "
                    + " | ".join(f"{np.sqrt(np.nanmean(zz[q] ** 2)):.2f} | "
                                 f"{int(np.sum(np.abs(zz[q]) > 2))}"
                                 for q in ("beta", "delta_10")) + " |")
    return ("\nEvery balanced split of the first 8 seeds (4 against 4), central fits, z "
            "against the seed-level variance model's error for 4 seeds x their windows "
            "(`errors.all_splits`): errors that cover another realisation give rms z ≈ 1. "
            "The model was estimated from these seeds, so this tests its form (seed plus "
            "window level), not an independent calibration.\n\n" + "\n".join(rows) + "\n")


def _preset_table(default_fits: str, whole: dict, preset_nested: bool) -> tuple[str, bool]:
    """Markdown: a few-seed preset's beta against the study's per width, and whether all agree."""
    from ..core.io import open_dataset

    ok_all = True
    d = open_dataset(default_fits, stage="fit", require=("beta", "beta_err"))
    rows = ["| 2b | preset beta (d) | study beta (d) | z | verdict |", "|---|---|---|---|---|"]
    for w, ref in whole.items():
        i = np.nonzero(np.isclose(d["width"].values, w))[0]
        if not len(i):
            continue
        bd, ed = float(d["beta"].values[i[0]]), float(d["beta_err"].values[i[0]])
        z = (bd - ref["beta"]) / difference_se(ed, ref["beta_se"], preset_nested)
        ok_all &= abs(z) <= 2.0
        rows.append(f"| {w:g} | {bd:.2f} ± {ed:.2f} | {ref['beta']:.2f} ± "
                    f"{ref['beta_se']:.2f} | {z:+.2f} | "
                    f"{'agree' if abs(z) <= 2 else 'DIFFER'} |")
    how = ("its windows are a subset of the study's, so the difference's error is "
           "sqrt(se_preset^2 - se_study^2)" if preset_nested else
           "independent runs: the difference's error is hypot(se_preset, se_study)")
    text = (f"\nThe preset {default_fits} against the study (all its seeds; {how}):\n\n"
            + "\n".join(rows) + "\n")
    return text, ok_all


def realisation_check(profile_paths, halves, p_fit: dict, var_path: str | None = None,
                      default_fits: str | None = None,
                      preset_nested: bool = False) -> tuple[str, bool]:
    """Markdown: split-half agreement per width (beta, delta_10, momentum balance) and, with
    `default_fits` (a beta_vs_width.nc of a few-seed preset), the preset against the study.
    Returns (text, all agree)."""
    from ..core.io import open_dataset

    var_ds = open_dataset(var_path) if var_path else None
    lines = ["| 2b | half | seeds x windows | beta (d) | delta_10 (d) | balance (%) |",
             "|---|---|---|---|---|---|"]
    zlines = ["| 2b | z(beta) | z(delta_10) | z(balance) | verdict |", "|---|---|---|---|---|"]
    ok_all = True
    whole = {}
    for prof in _load_profiles(profile_paths):
        w = float(prof.attrs["width"])
        these = halves or seed_halves(prof["seed"].values)
        res = split_half(prof, these, p_fit, float(prof.attrs.get("wall_exclusion", 2.0)),
                         var_ds)
        for tag, h_seeds in zip(("a", "b"), these):
            h = res[tag]
            lines.append(f"| {w:g} | {tag}: {_seed_list(h_seeds)} | {h['n_seeds']} x "
                         f"{h['n_windows'] / h['n_seeds']:.0f} "
                         f"| {h['beta']:.2f} ± {h['beta_se']:.2f} | {h['delta_10']:.2f} ± "
                         f"{h['delta_10_se']:.2f} | {100 * h['momentum_balance']:+.1f} ± "
                         f"{100 * h['momentum_balance_se']:.1f} |")
        z = res["z"]
        zlines.append(f"| {w:g} | {z['beta']:+.2f} | {z['delta_10']:+.2f} | "
                      f"{z['momentum_balance']:+.2f} | {'agree' if res['agree'] else 'DIFFER'} |")
        ok_all &= res["agree"]
        whole[w] = half_summary(prof, sorted(set(prof["seed"].values.tolist())), p_fit,
                                float(prof.attrs.get("wall_exclusion", 2.0)), None)
    which = (("seeds " + ",".join(map(str, halves[0])) + " (a) against "
              + ",".join(map(str, halves[1])) + " (b)") if halves else
             "each width's seeds in two halves, the lower half (a) against the upper (b)")
    text = ("Split halves: " + which + "; errors are the larger of the bootstrap's "
            "and the seed-level variance model's; agree means |z| <= 2 for all three.\n\n"
            + "\n".join(lines) + "\n\n" + "\n".join(zlines) + "\n")
    if var_ds is not None:
        text += _all_splits_table(profile_paths, p_fit, var_ds)
    if default_fits:
        preset_text, preset_ok = _preset_table(default_fits, whole, preset_nested)
        text += preset_text
        ok_all &= preset_ok
    return text, ok_all
