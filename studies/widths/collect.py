"""The widths campaign's small files, from its DEM runs as they land.

    python studies/widths/collect.py RESULTS [--config config/config.yaml --overlay config/widths.yaml]
        [--out studies/widths] [--full-column studies/full_column] [--blocked studies/blocked]
        [--lammps studies/lammps] [--lammps-full studies/lammps/full_column]

For every finished run RESULTS/runs/w*_t0_lid_free_s*.nc without one yet, the per-window
coarse-grained profile of that run (the profile stage's `coarse_grain_run`, current code)
goes to studies/widths/windows/{scene}.nc with the run's attributes and its cost (the
simulate rule's benchmark), so that a stopped machine loses no finished scene (raw runs are
never committed).  Then, from every windows file there is: the group profiles
(`profile.combine`, as the profile stage), the fits and beta_vs_width (the fit stage, without
a seed-variance model: a campaign's errors are its own), the seed-level variance
(seed_variance.nc, for groups of >= 3 seeds) and the split-half check (realisation.md).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from chuteflow import lab
from chuteflow.lab import campaign, keeping_unchanged_files, open_dataset, provenance, write_dataset
from chuteflow.lab import campaign as errors
from chuteflow.lab.campaign import assemble_group, collect_runs, load_config

HERE = Path(__file__).resolve().parent


def assemble(cfg: dict, out: Path, series: dict | None = None, seed_variance=None,
             machine: str | None = None) -> dict:
    """Group profiles, fits, beta_vs_width, seed variance and the split-half check; Fig. 6
    draws `series` (fig_beta's inputs `full`, `blocked`, `lammps`, `lammps_full`: lists of
    fit files) beside the campaign."""
    groups: dict[str, list[Path]] = {}
    for f in sorted((out / "windows").glob("*.nc")):
        groups.setdefault(f.stem.rsplit("_s", 1)[0], []).append(f)
    for sub in ("profiles", "fits"):
        (out / sub).mkdir(exist_ok=True)
    # a campaign's errors are its own; a small check may borrow a campaign's seed variance
    p_fit = {**cfg["fit"], "seed_variance": str(seed_variance) if seed_variance else None}
    fit_paths, prof_paths, seeds_of = [], [], {}
    for g, files in sorted(groups.items()):
        pp, fp, seeds = assemble_group(cfg, out, g, files, p_fit)
        prof_paths.append(str(pp))
        fit_paths.append(str(fp))
        seeds_of[g] = seeds
    if fit_paths:
        lab.beta_vs_width(fit_paths, {"fit": p_fit}, str(out / "fits" / "beta_vs_width.nc"))
        (out / "figures").mkdir(exist_ok=True)
        lab.make_figure("fig06_beta", {"beta": str(out / "fits" / "beta_vs_width.nc"),
                                    **(series or {})},
                     [str(out / "figures" / "fig06_beta.png")], {"dpi": 130})
        lab.make_figure("fig_column", {"profiles": prof_paths, "fits": fit_paths},
                     [str(out / "figures" / "fig_column.png")], {"dpi": 110})
    many = [p for p, g in zip(prof_paths, sorted(groups)) if len(seeds_of[g]) >= 3]
    if many:
        errors.write_seed_variance(many, p_fit, str(out / "seed_variance.nc"))
    (out / "weighting.md").write_text(weighting_table(prof_paths, fit_paths, p_fit))
    (out / "cost.md").write_text(cost_table(groups, *([machine] if machine else [])))
    full = [p for p, g in zip(prof_paths, sorted(groups)) if len(seeds_of[g]) >= 8]
    if full:
        default_fits = default_preset(cfg, out, full)
        text, _ = errors.realisation_check(full, None, p_fit,
                                            str(out / "seed_variance.nc"), default_fits,
                                            preset_nested=True)
        (out / "realisation.md").write_text(text)
    return seeds_of


def subset_bias(y, U, b, seeds, sym: bool, weighting: str, k: int = 2) -> float:
    """Mean beta over every k-seed subset of a profile (each fitted with its own windows'
    weights, as a k-seed run would be) minus beta of all seeds: the estimator's bias at
    k seeds (beta is near-linear in the data, so an unbiased estimator gives ~0)."""
    import itertools

    def one(rows):
        se = campaign.fit_errors(y, U[rows], b, sym, weighting)[0]
        return lab.fit_shear_zone(y, np.nanmean(U[rows], axis=0), b, se, sym)["beta"]

    full = one(np.ones(len(seeds), bool))
    subs = [one(np.isin(seeds, c)) for c in itertools.combinations(sorted(set(seeds)), k)]
    return float(np.mean(subs) - full)


def weighting_table(prof_paths, fit_paths, p_fit: dict) -> str:
    """beta of every production profile under each weighting against the reported error,
    and each estimator's bias at 2 seeds (the default preset's): weights estimated from a
    run's own few windows bias beta upward (campaign.WEIGHTINGS says why the default is equal
    weights)."""
    rows = [("| 2b | β reported (d) | ± err | weighting | χ²/dof vs noise | equal | floored "
             "| pooled | window | max change / err (equal, floored) | bias at 2 seeds: equal "
             "| floored |"),
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for pp, fp in zip(prof_paths, fit_paths):
        prof, f = open_dataset(pp), open_dataset(fp)
        y, U = prof["y_bin"].values, prof["u_window"].values
        b = float(prof.attrs["half_width"])
        sym = float(prof.attrs["tilt_deg"]) == 0
        seeds = prof["seed"].values
        beta, err = float(f["beta"]), float(f["beta_err"])
        other = {w: float(f[f"beta_{w}"]) for w in campaign.WEIGHTINGS}
        worst = max(abs(other[w] - beta) for w in ("none", "floored")) / err
        bias = ([subset_bias(y, U, b, seeds, sym, w) for w in ("none", "floored")]
                if len(set(seeds)) >= 3 else [np.nan, np.nan])
        rows.append(f"| {2 * b:g} | {beta:.2f} | {err:.2f} | {f.attrs.get('weighting', '?')} | "
                    f"{float(f['chi2_per_dof_noise']):.1f} | "
                    + " | ".join(f"{other[w]:.2f}" for w in campaign.WEIGHTINGS)
                    + f" | {worst:.2f} | {bias[0]:+.2f} | {bias[1]:+.2f} |")
    return ("β of the campaign's profiles under each weighting of the plug-parabola fit "
            "(`campaign.WEIGHTINGS`; equal = ordinary least squares, the default), the largest "
            "change between the equal-weight and floored fits in units of the reported error, "
            "and each estimator's bias at 2 seeds: the mean β over every 2-seed subset (each "
            "fitted with its own windows' weights, as the default preset's 2 seeds are) minus "
            "β of all seeds (`python studies/widths/collect.py`). The pooled and window fits "
            "weight the plug's small noise and follow the model's misfit there "
            "(χ²/dof against the noise alone ≫ 1).\n\n" + "\n".join(rows) + "\n")


def cost_table(groups: dict, machine: str = "this 2-core Intel Xeon VM") -> str:
    """CPU time of the campaign's runs (the simulate rule's benchmark files) per width, on
    `machine` (the campaigns before 2026-12-21 ran on the Xeon; later ones say theirs)."""
    rows = ["| group | runs | DEM CPU (core-hours) | mean per run (min) |", "|---|---|---|---|"]
    total = 0.0
    for g, files in sorted(groups.items()):
        cpu = [float(open_dataset(f).attrs.get("cost_benchmark_cpu_time", np.nan)) for f in files]
        total += float(np.nansum(cpu))
        rows.append(f"| {g} | {len(files)} | {np.nansum(cpu) / 3600:.2f} | "
                    f"{np.nanmean(cpu) / 60:.1f} |")
    rows.append(f"| all | {sum(len(f) for f in groups.values())} | {total / 3600:.2f} | |")
    return ("CPU time of the campaign's DEM runs so far (simulate benchmark files; packings "
            f"not included), on {machine}.\n\n" + "\n".join(rows) + "\n")


def default_preset(cfg: dict, out: Path, profile_paths: list[str]) -> str:
    """The default preset's vertical bins as a user's `snakemake --cores 2` makes them:
    seeds 1 and 2, 3 measured windows each.  Runs are deterministic and stop once their
    windows are measured, so the default's runs are the first 3 windows of the campaign's
    seeds 1 and 2 (same packings, numerics and onset).  Fitted as the fit stage does with
    the campaign's seed-level variance (fit.seed_variance); returns its beta_vs_width."""
    sub = out / "default_equivalent"
    sub.mkdir(exist_ok=True)
    p_fit = {**cfg["fit"], "seed_variance": str(out / "seed_variance.nc")}
    fit_paths = []
    for pp in profile_paths:
        prof = open_dataset(pp)
        w = prof["window"].values
        keep = np.isin(prof["seed"].values, [1, 2]) & (w % campaign.WINDOW_STRIDE < 3)
        d = prof.isel(window=np.nonzero(keep)[0])
        d = d.drop_vars([v for v in d.variables if str(v).endswith("_bounds")])
        name = Path(pp).name
        # the profile's summary variables are of all seeds: recombine from the windows
        per = [d.isel(window=np.nonzero(d["seed"].values == s)[0]) for s in (1, 2)]
        per = [x.drop_vars([v for v in x.data_vars if not str(v).endswith("_window")
                            and v != "seed"]) for x in per]
        attrs = [json.loads(open_dataset(out / "windows" / f"{Path(pp).stem}_s{s}.nc")
                            .attrs["run_attrs_json"]) for s in (1, 2)]
        comb = lab.combine_profiles([x.drop_vars("seed") for x in per], [1, 2], attrs,
                               cfg["profile"])
        comb.attrs["seeds_excluded"] = "none"
        comb.attrs.update(provenance("profile", {"profile": cfg["profile"]}, 0.0,
                                     note="seeds 1-2, first 3 windows of the campaign's runs"))
        write_dataset(comb, sub / name)
        fp = sub / f"fit_{name}"
        campaign.fit_scene(str(sub / name), {"fit": p_fit}, str(fp), log=sys.stderr,
                            seed_variance=p_fit.get("seed_variance"))
        fit_paths.append(str(fp))
    bvw = sub / "beta_vs_width.nc"
    lab.beta_vs_width(fit_paths, {"fit": p_fit}, str(bvw))
    return str(bvw)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("results", type=Path)
    ap.add_argument("--config", type=Path, default=Path("config/config.yaml"))
    ap.add_argument("--overlay", type=Path, nargs="*", default=[Path("config/widths.yaml")])
    ap.add_argument("--out", type=Path, default=HERE)
    ap.add_argument("--seed-variance", type=Path, default=None,
                    help="fit errors from this campaign's seed-level variance (few seeds)")
    ap.add_argument("--machine", default=None,
                    help="what the runs ran on, for cost.md (default: the 2-core Xeon VM "
                         "of the campaigns before 2026-12-21)")
    for flag, what in (("--full-column", "free-surface columns (studies/full_column)"),
                       ("--blocked", "rotation-blocked scenes (studies/blocked)"),
                       ("--lammps", "LAMMPS lid scenes (studies/lammps)"),
                       ("--lammps-full", "LAMMPS free-surface columns (studies/lammps/full_column)")):
        ap.add_argument(flag, type=Path, default=None,
                        help=f"a folder with fits/ of {what}, drawn beside the campaign in Fig. 6")
    a = ap.parse_args(argv)
    cfg = load_config(a.config, *a.overlay)

    def fits_in(folder):
        return sorted(str(f) for f in (folder / "fits").glob("w*.nc")) if folder else []

    series = {"full": fits_in(a.full_column), "blocked": fits_in(a.blocked),
              "lammps": fits_in(a.lammps), "lammps_full": fits_in(a.lammps_full)}
    with keeping_unchanged_files():   # a re-collect rewrites only what moved
        new = collect_runs(a.results, cfg, a.out)
        seeds = assemble(cfg, a.out, series, a.seed_variance, a.machine)
    print(f"collected {len(new)} new runs; groups: "
          + ", ".join(f"{g} ({len(s)} seeds)" for g, s in seeds.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
