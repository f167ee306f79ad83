"""Command line: `python -m chuteflow provenance FILE...` prints where a result came from;
`python -m chuteflow tradeoff-table results/tradeoff/summary.nc` prints the study as a table;
`python -m chuteflow beta-checks results [--out studies/beta_width]` the beta(2b) checks;
`python -m chuteflow config-doc` prints config/README.md (every config key);
`python -m chuteflow presets-table default=results [--project paper=config/paper.yaml]`
the presets table (cost and precision of real reproductions, projections);
`python -m chuteflow status [results]` every DEM run: done, running (progress, rate, time
left), stopped or failed."""
import argparse
import json
import sys

from .core.io import ResultFileError, open_dataset


def provenance(paths):
    for p in paths:
        try:
            ds = open_dataset(p)
        except ResultFileError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        a = ds.attrs
        print(f"== {p}")
        for key in ("title", "stage", "source", "history", "git_commit", "git_dirty", "host",
                    "wall_seconds"):
            print(f"{key:>14}: {a.get(key, '<missing>')}")
        for key in ("scene_json", "params_json", "versions_json"):
            if key in a:
                print(f"{key[:-5]:>14}: {json.dumps(json.loads(a[key]), sort_keys=True)}")
    return 0


def tradeoff_table(path):
    try:
        ds = open_dataset(path, stage="tradeoff")
    except ResultFileError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from .tradeoff.analysis import markdown_table

    print(markdown_table(ds))
    return 0


def presets_table(args):
    from pathlib import Path

    from .pipeline.presets import PresetError, overlay_size, table

    try:
        real = [(n, Path(d)) for n, d in (_name_value(a) for a in args.runs)]
        proj = [(n, *overlay_size(Path(f), Path(args.base_config)))
                for n, f in (_name_value(a) for a in args.project)]
        var = Path(args.seed_variance) if args.seed_variance else None
        if var is not None and not var.exists():
            raise PresetError(f"{var}: no such seed-variance file (--seed-variance)")
        print(table(real, Path(args.reference) if args.reference else None, proj, var), end="")
    except (PresetError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def realisation(args):
    import yaml

    from .fit import seed_variance as errors

    try:
        with open(args.config) as fh:
            p_fit = yaml.safe_load(fh)["fit"]
        if args.cmd == "seed-variance":
            ds = errors.write_seed_variance(args.profiles, p_fit, args.out)
            print(f"wrote {args.out}: widths {list(ds['width'].values)}, "
                  f"seeds {list(ds['n_seeds'].values)}")
            return 0
        halves = [[int(x) for x in h.split(",")] for h in args.halves.split("/")]
        if len(halves) != 2 or set(halves[0]) & set(halves[1]):
            raise ValueError(f"--halves {args.halves!r}: expected two disjoint seed lists "
                             "such as 1,2,3,4/5,6,7,8")
        text, ok = errors.realisation_check(args.profiles, halves, p_fit, args.seed_variance,
                                            args.preset_fits, args.preset_nested)
    except (ResultFileError, ValueError, OSError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(text, end="")
    return 0 if ok else 1


def refit(args):
    import yaml

    from .stages import reanalyse

    over = {}
    for a in args.set:
        k, sep, v = a.partition("=")
        if not (sep and k):
            print(f"error: --set {a!r}: expected KEY=VALUE of the fit section, e.g. "
                  "weighting=none", file=sys.stderr)
            return 2
        over[k] = yaml.safe_load(v)   # numbers, null, true/false as in a config file
    try:
        for d in args.studies:
            for f in reanalyse.refit(d, over):
                print(f"wrote {f}")
    except (ResultFileError, OSError, KeyError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def _name_value(arg: str) -> tuple[str, str]:
    from .pipeline.presets import PresetError

    name, sep, value = arg.partition("=")
    if not (sep and name and value):
        raise PresetError(f"{arg!r}: expected NAME=PATH, e.g. default=results")
    return name, value


def _parser() -> argparse.ArgumentParser:
    """The subcommands and their arguments."""
    ap = argparse.ArgumentParser(prog="python -m chuteflow")
    sub = ap.add_subparsers(dest="cmd", required=True)
    pv = sub.add_parser("provenance", help="print the provenance of result files")
    pv.add_argument("files", nargs="+")
    tt = sub.add_parser("tradeoff-table", help="print a trade-study summary as a markdown table")
    tt.add_argument("summary")
    bc = sub.add_parser("beta-checks", help="the beta(2b) checks as tables (studies/beta_width/"
                        "checks.md; with --out, also the small files behind them)")
    bc.add_argument("results", help="a results folder (fits/, profiles/, tradeoff/points/)")
    bc.add_argument("--out", help="folder to write checks.md, checks.csv and copies to")
    sub.add_parser("config-doc", help="print config/README.md from the schema and config.yaml")
    pt = sub.add_parser("presets-table", help="cost and precision of presets from real "
                        "reproductions (NAME=RESULTS_DIR ...), as a markdown table")
    pt.add_argument("runs", nargs="+", metavar="NAME=RESULTS_DIR")
    pt.add_argument("--reference", help="profile with the reference u(y) at 2b = 16")
    pt.add_argument("--project", nargs="*", default=[], metavar="NAME=OVERLAY.yaml",
                    help="presets projected from the first real one's runs")
    pt.add_argument("--base-config", default="config/config.yaml")
    pt.add_argument("--seed-variance", help="a seed-variance file (python -m chuteflow "
                    "seed-variance): projected errors from its model")
    sv = sub.add_parser("seed-variance", help="seed-level variance per width from the "
                        "profiles of a multi-seed study (the file fit.seed_variance reads)")
    sv.add_argument("profiles", nargs="+")
    sv.add_argument("--out", required=True)
    sv.add_argument("--config", default="config/config.yaml", help="for its fit section")
    rc = sub.add_parser("realisation-check", help="split-half agreement of a multi-seed "
                        "study, and a few-seed preset against it; exit 1 if any differ")
    rc.add_argument("profiles", nargs="+")
    rc.add_argument("--halves", required=True, metavar="1,2,3,4/5,6,7,8")
    rc.add_argument("--seed-variance")
    rc.add_argument("--preset-fits", help="beta_vs_width.nc of a few-seed preset")
    rc.add_argument("--preset-nested", action="store_true",
                    help="the preset's windows are a subset of the study's (its first windows "
                         "of the same seeds): the difference's error is sqrt(se_p^2 - se_s^2)")
    rc.add_argument("--config", default="config/config.yaml", help="for its fit section")
    wt = sub.add_parser("widths-table", help="the README's beta(2b) table from a folder with "
                        "fits/beta_vs_width.nc (results/ or studies/widths/)")
    wt.add_argument("folder")
    rf = sub.add_parser("refit", help="refit a study folder's fits from its profiles with "
                        "changed fit settings (and rebuild its beta_vs_width.nc)")
    rf.add_argument("studies", nargs="+", help="folders with profiles/ and fits/")
    rf.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a fit-section setting, e.g. weighting=none (repeatable)")
    _tool_parsers(sub)
    return ap



def _tool_parsers(sub) -> None:
    """The tools a DEM user reaches for: status, compare, export."""
    st = sub.add_parser("status", help="every DEM run below results folders: done, running "
                        "(progress, rate, time left), stopped or failed")
    st.add_argument("folders", nargs="*", default=["results"])
    st.add_argument("--stale-seconds", type=float, default=120.0,
                    help="a log quiet this long is not running")
    cp = sub.add_parser("compare", help="two results folders (or two fit files) side by "
                        "side: beta, delta_10, u_wall, U_inf with z, u(y), a joint chi-square")
    cp.add_argument("a", help="results folder (with fits/, profiles/) or fits/<scene>.nc")
    cp.add_argument("b", help="the same for the other side")
    cp.add_argument("--out", help="folder for compare.md and compare.png")
    ex = sub.add_parser("export", help="a run's grains (the band's, at the last sample or "
                        "every n-th) as extended XYZ for OVITO, ParaView or ASE")
    ex.add_argument("run", help="a run file (results/runs/<scene>.nc) or a scene id")
    ex.add_argument("--out", required=True, help="folder for <scene>.extxyz")
    ex.add_argument("--every", type=int, default=None,
                    help="every n-th sample (default: the last sample only)")
    ex.add_argument("--results", default="results", help="where a scene id's runs/ is")
    ex.add_argument("--picture", help="also draw the last frame, grains coloured by u, here")


def main(argv=None):
    args = _parser().parse_args(argv)
    if args.cmd == "status":
        from pathlib import Path

        from .pipeline.status import collect, table

        missing = [f for f in args.folders if not Path(f).is_dir()]
        if missing:
            print(f"error: no such results folder: {', '.join(missing)}", file=sys.stderr)
            return 2
        print(table(collect([Path(f) for f in args.folders], args.stale_seconds)), end="")
        return 0
    if args.cmd == "compare":
        from .pipeline.compare import run

        try:
            print(run(args.a, args.b, args.out), end="")
        except ResultFileError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        return 0
    if args.cmd == "export":
        from .pipeline.export import export

        try:
            dest = export(args.run, args.out, args.every, args.results, args.picture)
        except (ResultFileError, ValueError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(dest)
        return 0
    if args.cmd == "widths-table":
        from .core.tables import widths_table

        try:
            print(widths_table(args.folder), end="")
        except ResultFileError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        return 0
    if args.cmd in ("seed-variance", "realisation-check"):
        return realisation(args)
    if args.cmd == "refit":
        return refit(args)
    if args.cmd == "presets-table":
        return presets_table(args)
    if args.cmd == "config-doc":
        from .pipeline.configdoc import markdown

        print(markdown(), end="")
        return 0
    if args.cmd == "tradeoff-table":
        return tradeoff_table(args.summary)
    if args.cmd == "beta-checks":
        from .fit.beta_checks import run

        print(run(args.results, args.out), end="")
        return 0
    return provenance(args.files)


if __name__ == "__main__":
    sys.exit(main())
