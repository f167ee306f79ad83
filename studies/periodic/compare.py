"""The periodic column against the lid scene (studies/periodic/README.md): per width, beta,
delta_10, wall slip, plug velocity, the core's sigma_x, sigma_y and solid fraction, the
slope of tau(y), the walls' stress ratio against the widths campaign (studies/margins)
and the free-surface column, with a joint chi2 per width as the rule that allows for
chance; the profiles tau(y) and C(y) bin by bin by a permutation test over the seeds; and
the cost per d of travel beside the pymunk and LAMMPS lid scenes.

    python studies/periodic/compare.py [--runs studies/periodic/runs]
    python studies/periodic/compare.py --pipeline studies/periodic/pipeline

The study cell's runs (runs/) bin grains by centre in 1 d bins, the pipeline's profiles
spread them with its kernels: their profiles near the walls and bin by bin differ by
construction, so the study mode compares the scalars that do not depend on the binning
and the pipeline mode (the pipeline's periodic scene, the same profile stage as the lid
scene's) compares everything, bin by bin as well.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import xarray as xr
from chuteflow.lab import periodic
from chuteflow.lab.stats import normal_equivalent, welch_dof
from scipy import stats

HERE = Path(__file__).parent
ROOT = HERE.parent.parent
CAMPAIGN = ROOT / "studies" / "margins"
FULL = ROOT / "studies" / "full_column"      # the free-surface column (2b = 28, 44)
LAMMPS_LID = ROOT / "studies" / "lammps" / "preset" / "runs.csv"
P_CHANCE = 0.01     # a width whose joint chi2 is this improbable by chance differs
STUDY_SCALARS = ("beta", "delta_10", "u_wall", "u_inf", "sigma_x", "sigma_y", "tau_slope")
PIPELINE_SCALARS = STUDY_SCALARS + ("C_core", "mu_wall")
N_PERMUTATIONS = 5000   # above this many relabellings, a random sample of them


def rebin(y_fine: np.ndarray, v: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """A profile sampled at y_fine averaged over the 1 d bins centred at `centres` (the
    periodic cell's bins), as the mean of its linear interpolation across each bin."""
    return np.array([np.interp(np.linspace(c - 0.5, c + 0.5, 41), y_fine, v).mean()
                     for c in centres])


def seed_stats(y: np.ndarray, b: float, tau: np.ndarray, C: np.ndarray, sx: np.ndarray,
               sy: np.ndarray) -> dict:
    """One seed's profile quantities on the 1 d bins y (stresses in rho_s g d): the slope of
    tau(y) away from the walls' bins (|y| < b - 1; in the saturated column it is the weight
    the shear carries, rho g), the core's (|y| < b/2) solid fraction and the walls' stress
    ratio |tau|/P in the bin next to each wall."""
    inner, core = np.abs(y) < b - 1, np.abs(y) < 0.5 * b
    P = 0.5 * (sx + sy)
    return {"tau_slope": float(np.polyfit(y[inner], tau[inner], 1)[0]),
            "C_core": float(C[core].mean()),
            "mu_wall": float(0.5 * (abs(tau[0]) / P[0] + abs(tau[-1]) / P[-1])),
            "tau": tau, "C": C}


def periodic_seeds(runs: list[xr.Dataset]) -> list[dict]:
    """Each periodic run's seed_stats (its windows averaged)."""
    out = []
    for ds in runs:
        m = {k: ds[f"{k}_window"].values.mean(axis=0) for k in ("tau", "C", "sigma_x",
                                                                "sigma_y")}
        out.append(seed_stats(ds["y"].values, float(ds.attrs["half_width"]), m["tau"], m["C"],
                              m["sigma_x"], m["sigma_y"]))
    return out


def profile_seeds(p: xr.Dataset, centres: np.ndarray) -> list[dict]:
    """A pipeline profile's seeds (its windows of one seed averaged), rebinned to the
    periodic cell's 1 d bins and converted to rho_s g d (the profile's stresses are in
    rho g d, rho its bulk density rho_bulk_sim)."""
    rho, b = float(p.attrs["rho_bulk_sim"]), float(p.attrs["half_width"])
    seed = p["seed"].values
    out = []
    for s in sorted(set(seed.tolist())):
        w = seed == s
        m = {k: rebin(p["y"].values, p[f"{k}_window"].values[w].mean(axis=0), centres)
             for k in ("tau", "C", "sigma_x", "sigma_y")}
        out.append(seed_stats(centres, b, rho * m["tau"], m["C"], rho * m["sigma_x"],
                              rho * m["sigma_y"]))
    return out


def mean_se(v) -> tuple[float, float]:
    v = np.asarray(v, float)
    return float(v.mean()), (float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1
                             else math.nan)


def permutation_p(a: np.ndarray, b: np.ndarray, mask: np.ndarray,
                  seed: int = 0) -> tuple[float, float]:
    """p of 'the two scenes' seed profiles (rows of a and b) come from one distribution':
    the statistic sum over the masked bins of (mean_a - mean_b)^2 / (var_a/n_a + var_b/n_b),
    its distribution from every relabelling of the seeds between the scenes (a random
    N_PERMUTATIONS of them where there are more); exact under the null whatever the bins'
    correlations. Also the smallest p the relabellings can give (with equal groups the
    statistic is symmetric, so at least 2 / C(n, n_a)): a test whose smallest p is above
    P_CHANCE cannot reject. NaN with fewer than two seeds on a side."""
    from itertools import combinations

    if len(a) < 2 or len(b) < 2:
        return math.nan, math.nan
    x = np.vstack([a, b])[:, mask]
    n, na = len(x), len(a)

    def stat(idx):
        sel = np.zeros(n, bool)
        sel[list(idx)] = True
        xa, xb = x[sel], x[~sel]
        var = xa.var(axis=0, ddof=1) / len(xa) + xb.var(axis=0, ddof=1) / len(xb)
        return float(np.sum((xa.mean(axis=0) - xb.mean(axis=0)) ** 2 / var))

    t0 = stat(range(na))
    if math.comb(n, na) <= N_PERMUTATIONS:
        ts = np.asarray([stat(c) for c in combinations(range(n), na)])
        p_min = float(np.mean(ts >= ts.max() - 1e-12))
    else:
        rng = np.random.default_rng(seed)
        ts = np.asarray([t0] + [stat(rng.choice(n, na, replace=False))
                                for _ in range(N_PERMUTATIONS - 1)])
        p_min = 1.0 / N_PERMUTATIONS
    return float(np.mean(ts >= t0 - 1e-12)), p_min


def profile_tests(per: list[dict], ref: list[dict], y: np.ndarray, b: float) -> dict:
    """tau(y) and C(y), bin by bin on |y| < b - 1 (the walls' bins are the scalar
    mu_wall's): the permutation p, the smallest p the seeds allow and the largest
    |difference| over the bins."""
    mask = np.abs(y) < b - 1
    out = {}
    for k in ("tau", "C"):
        a = np.array([s[k] for s in per])
        r = np.array([s[k] for s in ref])
        p, p_min = permutation_p(a, r, mask)
        out[k] = {"p": p, "p_min": p_min, "bins": int(mask.sum()),
                  "max_diff": float(np.max(np.abs(a.mean(axis=0) - r.mean(axis=0))[mask]))}
    return out


def lid_values(width: float, folder: Path = CAMPAIGN, column: str = "lid") -> dict:
    """A study's reported values (fits) and the core's stresses (profile) at one width (the
    widths campaign's lid scene by default), the stresses converted to rho_s g d (the
    profile's unit is rho g d, rho its bulk density)."""
    name = f"w{width:g}_t0_{column}_free.nc"
    f = xr.open_dataset(folder / "fits" / name, engine="netcdf4")
    p = xr.open_dataset(folder / "profiles" / name, engine="netcdf4")
    rho = float(p.attrs["rho_bulk_sim"])
    b = float(p.attrs["half_width"])
    core = np.abs(p["y"].values) < 0.5 * b
    out = {"beta": (float(f["beta"]), float(f["beta_err"])),
           "delta_10": (float(f["delta_10"]), float(f["delta_10_err"])),
           "u_wall": (0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"])),
                      float(f["u_wall_err"])),
           "u_inf": (float(f["u_inf"]), float(f["u_inf_err"]))}
    for s in ("sigma_x", "sigma_y"):
        v = p[s].values[core].mean() * rho
        se = p[f"{s}_se"].values[core].mean() * rho
        out[s] = (float(v), float(se))
    mu = 0.5 * (float(p["wall_mu_lower"]) + float(p["wall_mu_upper"]))
    out["mu_wall_contacts"] = (mu, 0.5 * math.hypot(float(p["wall_mu_lower_se"]),
                                                     float(p["wall_mu_upper_se"])))
    seeds = len(str(p.attrs["seeds"]).split(","))
    centres = -b + 0.5 + np.arange(int(round(2 * b)))
    per_seed = profile_seeds(p, centres)
    for k in ("tau_slope", "C_core", "mu_wall"):
        out[k] = mean_se([s[k] for s in per_seed])
    out["per_seed"] = per_seed
    # the reported errors of the fits hold for another realisation (the seed-level variance
    # model): taken as known; a profile's seed-level standard error has seeds - 1 dof
    out["dof"] = {k: (seeds - 1 if f"{k}_se_seeds" in f and np.isclose(
        float(f[f"{k}_err"]), float(f[f"{k}_se_seeds"])) else math.inf)
        for k in ("beta", "delta_10", "u_wall", "u_inf")} | {
        k: seeds - 1 for k in ("sigma_x", "sigma_y", "tau_slope", "C_core", "mu_wall")}
    # one seed's scatter (the campaign's per-seed sd): a one-seed periodic value's error
    out["seed_sd"] = {k: float(np.std(f[f"{k}_per_seed"].values, ddof=1))
                      for k in ("beta", "delta_10", "u_wall", "u_inf") if f"{k}_per_seed" in f}
    return out | {"seeds": seeds}


def lid_cost(width: float) -> dict:
    """CPU seconds per d of plate travel of the lid scene: pymunk (the campaign's windows
    files: benchmark CPU time over total travel) and LAMMPS (its preset's runs.csv)."""
    per = []
    for w in sorted((CAMPAIGN / "windows").glob(f"w{width:g}_t0_lid_free_s*.nc")):
        ds = xr.open_dataset(w, engine="netcdf4")
        a = json.loads(ds.attrs["run_attrs_json"])
        per.append(float(ds.attrs["cost_benchmark_cpu_time"]) / float(a["total_travel"]))
    out = {"pymunk_lid": float(np.mean(per)) if per else math.nan}
    if LAMMPS_LID.exists():
        import csv

        rows = [r for r in csv.DictReader(LAMMPS_LID.open())
                if r["scene"].startswith(f"w{width:g}_t0_lid_free_s")]
        v = 0.1 if width >= 40 else 0.05
        out["lammps_lid"] = (float(np.mean([float(r["stepping_s"]) / (int(r["steps"])
                                            * float(r["dt"]) * v) for r in rows]))
                             if rows else math.nan)
    return out


def z_rows(s: dict, lid: dict, keys=STUDY_SCALARS) -> tuple[list, float, int, float]:
    """Each quantity's periodic and reference values, z and its degrees of freedom; the
    joint chi2 of the normal-equivalent z's, k and p. s and lid hold (value, error) pairs
    and their errors' degrees of freedom under "dof"."""
    rows, chi2 = [], 0.0
    for key in keys:
        a, ae = s[key]
        na = s["dof"].get(key, math.inf)
        if s["seeds"] == 1:     # no scatter of its own: the lid campaign's one-seed sd
            ae, na = lid["seed_sd"].get(key, math.nan), lid["seeds"] - 1
        b, be = lid[key]
        nb = lid["dof"].get(key, math.inf)
        z = (a - b) / math.hypot(ae, be) if np.isfinite(ae) else math.nan
        dof = welch_dof(ae * ae, na, be * be, nb)
        zn = normal_equivalent(z, dof)
        rows.append((key, a, ae, b, be, z, dof, zn))
        chi2 += zn * zn if np.isfinite(zn) else 0.0
    k = sum(np.isfinite(r[7]) for r in rows)
    return rows, chi2, k, float(stats.chi2.sf(chi2, k)) if k else math.nan


def study_values(runs: list[xr.Dataset]) -> dict:
    """The study cell's runs of one width as lid_values has them: (mean, seed-level
    standard error) of each quantity, with its seeds' profile stats."""
    s = periodic.summary(runs)
    out = {k: (s[k], s[f"{k}_se"]) for k in ("beta", "delta_10", "u_wall", "u_inf", "sigma_x",
                                               "sigma_y", "drag_over_weight")}
    per = periodic_seeds(runs)
    for k in ("tau_slope", "C_core", "mu_wall"):
        out[k] = mean_se([x[k] for x in per])
    # every error here is the seeds' scatter: the fits' over the seeds whose fit succeeded,
    # the profile stats' over every run
    dof = {k: s["seeds"] - 1 for k in out} | {k: len(per) - 1 for k in
                                               ("tau_slope", "C_core", "mu_wall")}
    return out | {"seeds": s["seeds"], "per_seed": per, "seed_sd": {}, "dof": dof}


def compare_width(s: dict, width: float, y: np.ndarray, pipeline: bool) -> dict:
    """One width's periodic values s against the lid scene and the free-surface column: the
    joint chi2 of the scalars, and in pipeline mode the profile tests."""
    b = 0.5 * width
    keys = PIPELINE_SCALARS if pipeline else STUDY_SCALARS
    out = {"width": width, "seeds": s["seeds"], "refs": {}}
    for name, folder, column in (("lid scene", CAMPAIGN, "lid"),
                                 ("free-surface column", FULL, "full")):
        if not (folder / "fits" / f"w{width:g}_t0_{column}_free.nc").exists():
            continue
        ref = lid_values(width, folder, column)
        rows, chi2, k, p = z_rows(s, ref, keys)
        out["refs"][name] = {"rows": rows, "chi2": chi2, "k": k, "p": p, "seeds": ref["seeds"],
                             "mu_wall": ref["mu_wall"], "C_core": ref["C_core"],
                             "profiles": (profile_tests(s["per_seed"], ref["per_seed"], y, b)
                                          if pipeline else None)}
    return out


def profile_sentence(prof: dict) -> str:
    """The profile tests of one width against one reference, in words."""
    parts = []
    for k, name, unit in (("tau", "τ(y)", " ρ_s g d"), ("C", "C(y)", "")):
        q = prof[k]
        if not np.isfinite(q["p"]):
            verdict = "not tested (one seed on a side)"
        elif q["p"] < P_CHANCE:
            verdict = "differs"
        elif q["p_min"] > P_CHANCE:
            verdict = (f"consistent; cannot reject with these seeds (smallest possible p "
                       f"{q['p_min']:.3f})")
        else:
            verdict = "consistent with chance"
        parts.append(f"{name} over its {q['bins']} inner bins: permutation p = {q['p']:.3f}, "
                     f"{verdict} (largest difference {q['max_diff']:.3f}{unit})")
    return "Profiles, bin by bin: " + "; ".join(parts) + "."


STUDY_HEAD = (
    "Generated by `python studies/periodic/compare.py` from `studies/periodic/runs/` (the "
    "study cell), the widths campaign (`studies/margins/`) and the free-surface column "
    "(`studies/full_column/`). Periodic: LAMMPS, mean ± standard error over its seeds (4 "
    "windows of 10 d each); references: their reported values (fits) and their seeds' "
    "profiles. The cell bins grains by centre in 1 d bins, so here only the quantities "
    "that do not depend on the binning are compared (`compare_pipeline.md` has the "
    "pipeline's periodic scene, profiled as the lid scene is, bin by bin).")
PIPELINE_HEAD = (
    "Generated by `python studies/periodic/compare.py --pipeline studies/periodic/pipeline` "
    "from the pipeline's periodic scene (`config/periodic.yaml`: the same profile and fit "
    "stages as the lid scene's), the widths campaign (`studies/margins/`) and the "
    "free-surface column (`studies/full_column/`): reported values (fits) and seeds' "
    "profiles on both sides.")
COMMON = (
    "Stresses in ρ_s g d, the core |y| < b/2. tau_slope: dτ/dy over |y| < b − 1 (ρ_s g; "
    "in the saturated column, the weight the shear carries); C_core: the core's solid "
    "fraction (the pipeline's: the experiment's 1.5 d sliding box, averaged over 1 d "
    "bins); mu_wall: |τ|/P in the 1 d bin next to each wall. Each z is taken at its real "
    "weight: its errors from few seeds make it a Student's t with the Welch–Satterthwaite "
    "degrees of freedom (dof; a fit's reported error counts as known unless it is the "
    "between-seed one, seeds − 1), and it is read as the normal z of the same tail "
    "probability ('normal z'). Rule for chance: a width differs if any of its k quantities "
    f"has a two-sided p below {P_CHANCE:g}/k (Bonferroni: valid whatever the quantities' "
    "correlations, and β, δ₁₀ and U∞ are correlated); the joint χ² of the normal z's is "
    "shown beside it, but it assumes them independent. A width with one "
    "periodic seed takes the lid campaign's one-seed standard deviation as that seed's "
    "error (stresses: none, so no z).")
PROFILE_RULE = (
    "The profiles τ(y) and C(y) bin by bin on |y| < b − 1: a permutation test over the "
    "seeds of both scenes (the statistic Σ Δ²/(s²_a/n_a + s²_b/n_b) over the bins, its "
    "distribution from every relabelling of the seeds), exact whatever the bins' "
    f"correlations, the same threshold p < {P_CHANCE:g}; with few seeds the smallest p "
    "the relabellings can give may lie above it (4 seeds against 2: 1/15; 4 against 4: "
    "2/70), and such a test is said to be unable to reject.")


def markdown(results: list[dict], pipeline: bool) -> str:
    title = "The periodic column against the lid scene" + (", through the pipeline"
                                                           if pipeline else "")
    head = (PIPELINE_HEAD if pipeline else STUDY_HEAD) + " " + COMMON
    lines = [f"# {title}", "", head + (" " + PROFILE_RULE if pipeline else ""), ""]
    for r in results:
        extra = (f"period L = {r['length']:g} d, {r['grains']} grains; " if "length" in r
                 else "")
        lines += [f"## 2b = {r['width']:g} ({extra}{r['seeds']} periodic seeds)", ""]
        for name, f in r["refs"].items():
            lines += [f"Against the {name} ({f['seeds']} seeds):", "",
                      f"| quantity | periodic | {name} | z | dof | normal z |",
                      "|---|---|---|---|---|---|"]
            for key, a, ae, b, be, z, dof, zn in f["rows"]:
                lines.append(f"| {key} | {a:.3f} ± {ae:.3f} | {b:.3f} ± {be:.3f} | {z:+.2f} | "
                             f"{'∞' if not np.isfinite(dof) else f'{dof:.1f}'} | {zn:+.2f} |")
            worst = max(f["rows"], key=lambda r: abs(r[7]) if np.isfinite(r[7]) else -1)
            p_worst = float(2 * stats.norm.sf(abs(worst[7])))
            verdict = ("differs" if p_worst < P_CHANCE / max(f["k"], 1)
                       else "consistent with chance")
            text = (f"Largest |normal z| {abs(worst[7]):.2f} ({worst[0]}), p = {p_worst:.3f} "
                    f"against {P_CHANCE:g}/{f['k']}: {verdict}. Joint χ² = {f['chi2']:.2f} over "
                    f"{f['k']} quantities, p = {f['p']:.3f} (if independent).")
            if f["profiles"]:
                text += " " + profile_sentence(f["profiles"])
            else:
                text += (" Not compared, because the cell bins grains by centre (a layered "
                         "packing puts whole layers in or out of a bin): the core's solid "
                         f"fraction {r['C_core'][0]:.3f} ± {r['C_core'][1]:.3f} here, "
                         f"{f['C_core'][0]:.3f} ± {f['C_core'][1]:.3f} there; the walls' stress "
                         f"ratio {r['mu_wall'][0]:.3f} ± {r['mu_wall'][1]:.3f} here, "
                         f"{f['mu_wall'][0]:.3f} ± {f['mu_wall'][1]:.3f} there.")
            lines += ["", text, ""]
        if "drag" in r:
            lines += [(f"During the measurement (servo fixed) the rods carry {r['drag'][0]:.3f} "
                       f"± {r['drag'][1]:.3f} of the weight. Cost per d of travel as the runs "
                       "recorded it, on different machines and loads (the side-by-side CPU "
                       "timing is `cost.md`): periodic (LAMMPS, wall seconds of stepping on "
                       f"this 2-core AMD EPYC VM beside other runs) {r['cost']:.1f}; lid scene, "
                       f"pymunk CPU-s {r['pymunk_lid']:.1f} (the campaign's runs, on the Xeon "
                       f"VM of its cost.md); lid scene, LAMMPS "
                       f"{r.get('lammps_lid', math.nan):.1f} (`studies/lammps/preset/runs.csv`)."),
                      ""]
    return "\n".join(lines)


def study_width(runs: list[xr.Dataset]) -> dict:
    """One width of the study cell's runs against both references, with its controls
    and cost."""
    s = study_values(runs)
    width = float(runs[0].attrs["width"])
    out = compare_width(s, width, runs[0]["y"].values, pipeline=False)
    travel = [float(r["travel"].values[-1]) for r in runs]
    out |= {"length": float(runs[0].attrs["length"]), "grains": int(runs[0]["n_grains"]),
            "mu_wall": s["mu_wall"], "C_core": s["C_core"], "drag": s["drag_over_weight"],
            "cost": float(np.mean([float(r.attrs["stepping_seconds"]) / t
                                   for r, t in zip(runs, travel)])), **lid_cost(width)}
    return out


def pipeline_width(folder: Path, width: float) -> dict:
    """One width of the pipeline's periodic scene (folder/fits, folder/profiles)."""
    s = lid_values(width, folder, "periodic")
    y = -0.5 * width + 0.5 + np.arange(int(round(width)))
    return compare_width(s, width, y, pipeline=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default=HERE / "runs", type=Path)
    ap.add_argument("--pipeline", type=Path, default=None,
                    help="a folder of the pipeline's periodic fits/ and profiles/")
    a = ap.parse_args(argv)
    if a.pipeline:
        widths = sorted(float(f.name[1:].split("_")[0])
                        for f in (a.pipeline / "fits").glob("w*_t0_periodic_free.nc"))
        if not widths:
            raise SystemExit(f"{a.pipeline / 'fits'}: no w*_t0_periodic_free.nc fits")
        results = [pipeline_width(a.pipeline, w) for w in widths]
        out = HERE / "compare_pipeline.md"
    else:
        by_width = {}
        for f in sorted(a.runs.glob("w*.nc")):
            ds = xr.open_dataset(f, engine="netcdf4")
            by_width.setdefault(float(ds.attrs["width"]), []).append(ds)
        results = [study_width(v) for _, v in sorted(by_width.items())]
        out = HERE / "compare.md"
    out.write_text(markdown(results, pipeline=bool(a.pipeline)))
    print(out.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
