"""Are two reproductions the same within their errors?  For every scene both folders hold:
β and δ₁₀ (fits) with Δ in combined standard errors, the rms difference of u(y) against the
rms of the combined standard errors, the momentum balance, the mean and largest grain overlap
(runs), and the DEM cost per grain-step.  Prints markdown; touches nothing.

    python studies/speed/compare_results.py OLD_RESULTS NEW_RESULTS [--out FILE.md]

For a change that touches the DEM (e.g. the speed settings: studies/speed/equivalence.md):
results must agree within their errors; for a pure refactor they must be bit-identical (`cmp`
the files instead).
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np
import xarray as xr


def _fit(res: Path, scene: str) -> dict:
    with xr.open_dataset(res / "fits" / f"{scene}.nc") as f:
        return {k: float(f[k]) for k in ("beta", "beta_se", "delta_10", "delta_10_se")}


def _profile(res: Path, scene: str) -> dict:
    with xr.open_dataset(res / "profiles" / f"{scene}.nc") as p:
        return {"u": p["u"].values, "u_se": p["u_se"].values,
                "balance": float(p["momentum_balance"]) if "momentum_balance" in p else math.nan,
                "balance_se": (float(p["momentum_balance_se"]) if "momentum_balance_se" in p
                               else math.nan)}


def _runs(res: Path, scene: str) -> dict:
    overl, mean_ov, cost, overhead = [], [], [], []
    for f in sorted((res / "runs").glob(f"{scene}_s*.nc")):
        with xr.open_dataset(f) as r:
            overl.append(float(r["overlap_max"].max()))
            mean_ov.append(float(r["overlap_mean"].mean()))
            cost.append(float(r.attrs["stepping_seconds"]) / (float(r.attrs["steps"])
                                                              * float(r.attrs["n_grains"])))
            overhead.append(float(r.attrs.get("overhead_fraction", math.nan)))
    return {"overlap_max": max(overl, default=math.nan),
            "overlap_mean": float(np.mean(mean_ov)) if mean_ov else math.nan,
            "us_per_grain_step": 1e6 * float(np.mean(cost)) if cost else math.nan,
            "overhead": float(np.nanmax(overhead)) if overhead else math.nan}


def compare(old: Path, new: Path) -> str:
    scenes = sorted({f.stem for f in (old / "fits").glob("w*.nc")}
                    & {f.stem for f in (new / "fits").glob("w*.nc")})
    if not scenes:
        raise SystemExit(f"error: {old}/fits and {new}/fits share no scene")
    head = ("| scene | β old | β new | Δβ / σ | δ₁₀ old | δ₁₀ new | Δδ₁₀ / σ | rms Δu (rms σ) | "
            "balance old → new | max overlap old → new | μs per grain-step old → new |")
    out = [head, "|---" * 11 + "|"]
    zs = []
    for sc in scenes:
        fo, fn = _fit(old, sc), _fit(new, sc)
        po, pn = _profile(old, sc), _profile(new, sc)
        ro, rn = _runs(old, sc), _runs(new, sc)
        zb = (fn["beta"] - fo["beta"]) / math.hypot(fo["beta_se"], fn["beta_se"])
        zd = (fn["delta_10"] - fo["delta_10"]) / math.hypot(fo["delta_10_se"], fn["delta_10_se"])
        zs += [zb, zd]
        du = float(np.sqrt(np.nanmean((pn["u"] - po["u"]) ** 2)))
        su = float(np.sqrt(np.nanmean(po["u_se"] ** 2 + pn["u_se"] ** 2)))
        out.append(f"| {sc} | {fo['beta']:.2f} ± {fo['beta_se']:.2f} | {fn['beta']:.2f} ± "
                   f"{fn['beta_se']:.2f} | {zb:+.1f} | {fo['delta_10']:.2f} | {fn['delta_10']:.2f} "
                   f"| {zd:+.1f} | {du:.3f} ({su:.3f}) | {po['balance']:+.3f} → "
                   f"{pn['balance']:+.3f} | {ro['overlap_max']:.4f} → {rn['overlap_max']:.4f} | "
                   f"{ro['us_per_grain_step']:.2f} → {rn['us_per_grain_step']:.2f} |")
    zs = np.array([z for z in zs if np.isfinite(z)])
    chi2 = float(np.sum(zs ** 2))
    return ("\n".join(out) + f"\n\nΣ(Δ/σ)² = {chi2:.1f} over {len(zs)} differences (β and δ₁₀ "
            f"of each scene; ≈ {len(zs)} expected if only noise differs; largest |Δ/σ| "
            f"{np.abs(zs).max():.1f}).\n")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    text = (f"`python studies/speed/compare_results.py {' '.join(sys.argv[1:])}`\n\n"
            + compare(Path(a.old), Path(a.new)))
    print(text, end="")
    if a.out:
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()
