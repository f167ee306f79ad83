"""beta against the bin width, check by check: one table from the results.

Reads only small derived files: results/fits/beta_vs_width.nc and the vertical bins' fits
and profiles of a reproduction, the trade-study points (results/tradeoff/points/*.nc) and,
where present, the DEM runs' attributes (lid load reached by the servo).  Writes
`checks.md` (the README's tables) and `checks.csv`, and copies the small files it read
into the output folder (a tracked folder, so the numbers survive the machine):

    python -m chuteflow beta-checks results --out studies/beta_width
"""
from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path

import numpy as np

from ..core.io import ResultFileError, open_dataset

# Each study point and what it is compared with: a production width ("w<2b>") or a point.
COMPARISONS = (
    ("iter_40_w44", "w44", "solver: 40 iterations (production 20)"),
    ("iter_80_w44", "w44", "solver: 80 iterations (production 20)"),
    ("dt_0.005_w44", "w44", "time step 0.005 (production 0.01)"),
    ("default_w44", "w44", "production numerics, seeds 3-4 (noise)"),
    ("margins_3b_w44", "w44", "margins 3b (production 2b)"),
    ("margins_3b_w16", "w16", "margins 3b (production 2b)"),
    ("pressure_x2.75_w16", "pressure_ref_w16", "stress level of 2b = 44 (g x 2.75, V x 1.66)"),
)


def _scalar(ds, key) -> float:
    return float(ds[key]) if key in ds else math.nan


def production(results: Path) -> dict[str, dict]:
    """Per vertical free width of the reproduction: beta, shape-free widths, slip, plug,
    momentum balance, all with their standard errors, and the lid's K mu_eff."""
    bw = open_dataset(results / "fits" / "beta_vs_width.nc", stage="fit")
    out = {}
    for i, w in enumerate(bw["width"].values):
        group = f"w{w:g}_t0_lid_free"
        prof = open_dataset(results / "profiles" / f"{group}.nc", stage="profile")
        row = {"width": float(w), "u": prof["u"].values, "u_se": prof["u_se"].values}
        for key in ("beta", "beta_se", "delta_10", "delta_10_se", "delta_e", "delta_e_se",
                    "u_wall", "u_wall_se", "u_inf", "u_inf_se"):
            row[key] = float(bw[key].values[i]) if key in bw else math.nan
        row["momentum_balance"] = _scalar(prof, "momentum_balance")
        row["momentum_balance_se"] = _scalar(prof, "momentum_balance_se")
        row["n_windows"] = int(prof.sizes["window"])
        row["seeds"] = prof.attrs.get("seeds", "")
        kmu = []
        for run in sorted((results / "runs").glob(f"{group}_s*.nc")):
            try:
                kmu.append(float(open_dataset(run, stage="simulate").attrs["lid_k_mu_eff"]))
            except (ResultFileError, KeyError):
                pass
        row["lid_k_mu_eff"] = float(np.mean(kmu)) if kmu else math.nan
        out[f"w{w:g}"] = row
    return out


def study_point(results: Path, name: str) -> dict | None:
    path = results / "tradeoff" / "points" / f"{name}.nc"
    if not path.exists():
        return None
    p = open_dataset(path, stage="tradeoff")
    row = {k: _scalar(p, k) for k in p.data_vars if p[k].ndim == 0}
    row.update(u=p["u"].values, width=float(p.attrs["width"]), seeds=p.attrs["seeds"],
               failure=p.attrs.get("failure", ""))
    return row


def compare(point: dict, ref: dict) -> dict:
    """Difference of a point from its comparison, with the combined standard error."""
    d_beta = point["beta"] - ref["beta"]
    se = math.hypot(point["beta_se"], ref["beta_se"])
    d10 = point.get("delta_10", math.nan) - ref.get("delta_10", math.nan)
    se10 = math.hypot(point.get("delta_10_se", math.nan), ref.get("delta_10_se", math.nan))
    u_rms = (float(np.sqrt(np.nanmean((point["u"] - ref["u"]) ** 2)))
             if len(point["u"]) == len(ref["u"]) else math.nan)
    return {"d_beta": d_beta, "d_beta_se": se, "d_delta_10": d10, "d_delta_10_se": se10,
            "u_rms_diff": u_rms, "within_2se": abs(d_beta) <= 2 * se}


def _pm(x, se, fmt="{:.2f}"):
    if not np.isfinite(x):
        return "—"
    return fmt.format(x) + (" ± " + fmt.replace("+", "").format(se) if np.isfinite(se) else "")


def markdown(prod: dict, points: list[tuple]) -> str:
    lines = [("| 2b | seeds × windows | β (d) | δ₁₀ (d) | δₑ (d) | u_wall | U∞ | "
              "momentum balance | lid K μ_eff |"), "|---" * 9 + "|"]
    for key, r in sorted(prod.items(), key=lambda kv: kv[1]["width"]):
        n_seeds = len(str(r["seeds"]).split(","))
        lines.append(
            f"| {r['width']:g} | {n_seeds} × {r['n_windows'] // max(n_seeds, 1)} | "
            f"{_pm(r['beta'], r['beta_se'])} | {_pm(r['delta_10'], r['delta_10_se'])} | "
            f"{_pm(r['delta_e'], r['delta_e_se'])} | {_pm(r['u_wall'], r['u_wall_se'], '{:.3f}')} | "
            f"{_pm(r['u_inf'], r['u_inf_se'], '{:.3f}')} | "
            f"{_pm(r['momentum_balance'], r['momentum_balance_se'], '{:+.3f}')} | "
            f"{r['lid_k_mu_eff']:.3f} |")
    if points:
        lines += ["", ("| check | point | 2b | seeds | β (d) | Δβ vs comparison (d) | "
                       "Δδ₁₀ (d) | rms Δu | momentum balance | max overlap | "
                       "β trend per window (d) | wall drift (d) |"), "|---" * 12 + "|"]
        for what, name, p, c in points:
            if p.get("failed", 0):
                lines.append(f"| {what} | {name} | {p['width']:g} | {p['seeds']} | stopped: "
                             f"{p['failure']} | | | | | | | |")
                continue
            lines.append(
                f"| {what} | {name} | {p['width']:g} | {p['seeds']} | "
                f"{_pm(p['beta'], p['beta_se'])} | {_pm(c['d_beta'], c['d_beta_se'], '{:+.2f}')} | "
                f"{_pm(c['d_delta_10'], c['d_delta_10_se'], '{:+.2f}')} | {c['u_rms_diff']:.3f} | "
                f"{_pm(p['momentum_balance'], p['momentum_balance_se'], '{:+.3f}')} | "
                f"{100 * p['overlap_max']:.1f}% | "
                f"{_pm(p.get('beta_window_trend', math.nan), p.get('beta_window_trend_se', math.nan), '{:+.2f}')} | "
                f"{p.get('wall_drift', math.nan):.0f} |")
    return "\n".join(lines) + "\n"


def run(results: str, out: str | None = None) -> str:
    results = Path(results)
    prod = production(results)
    rows = []
    for name, against, what in COMPARISONS:
        p = study_point(results, name)
        ref = prod.get(against) if against.startswith("w") and against[1:].isdigit() \
            else study_point(results, against)
        if p is None or ref is None:
            continue
        rows.append((what, name, p, compare(p, ref) if not p.get("failed", 0) else {}))
    text = markdown(prod, rows)
    if out:
        _save(results, Path(out), prod, rows, text)
    return text


def _save(results: Path, out: Path, prod: dict, rows: list, text: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "checks.md").write_text(text)
    with open(out / "checks.csv", "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["kind", "name", "width", "quantity", "value"])
        for key, r in prod.items():
            for q, v in r.items():
                if np.ndim(v) == 0 and q != "seeds":
                    wr.writerow(["production", key, r["width"], q, v])
        for what, name, p, c in rows:
            for q, v in {**{k: v for k, v in p.items() if np.ndim(v) == 0}, **c}.items():
                if isinstance(v, (int, float, np.floating, bool)):
                    wr.writerow(["point", name, p["width"], q, float(v)])
    # the small derived files behind the numbers (never the raw runs)
    for sub, pattern in (("fits", "*.nc"), ("profiles", "*.nc"),
                         ("tradeoff/points", "*.nc")):
        src = results / sub
        if src.exists():
            (out / sub).mkdir(parents=True, exist_ok=True)
            for f in src.glob(pattern):
                shutil.copy2(f, out / sub / f.name)
