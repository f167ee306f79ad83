"""Re-run the stages after `fit` on an existing results folder (chuteflow.stages.reanalyse).

    python studies/widths/reanalyse.py SRC_RESULTS OUT_RESULTS [--from-runs]
        [--configfile config/config.yaml [overlay.yaml ...]]

A committed study's post/ folder is a workflow target instead:
`snakemake studies/<study>/post/summary.csv --cores 1` (its configs in studies/<study>/study.yaml).
"""
import argparse
import sys

from chuteflow.lab import campaign as reanalyse


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("out")
    ap.add_argument("--configfile", nargs="+", default=["config/config.yaml"],
                    help="config.yaml and overlays, merged as Snakemake merges --configfile")
    ap.add_argument("--from-runs", action="store_true",
                    help="coarse-grain and fit the DEM runs of SRC_RESULTS/runs again")
    a = ap.parse_args(argv)
    reanalyse.reanalyse(a.src, a.out, reanalyse.merged_config(a.configfile), from_runs=a.from_runs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
