"""Run the periodic columns of studies/periodic/series.yaml (README there), one netCDF per
run in runs/, skipping those that exist (a killed series resumes).

    python studies/periodic/run_series.py [series.yaml] [--only NAME ...] [--out DIR]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml
from chuteflow.lab import series
from chuteflow.lab.periodic import column_name, run_column

HERE = Path(__file__).parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("series", nargs="?", default=HERE / "series.yaml", type=Path)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--out", default=HERE / "runs", type=Path)
    a = ap.parse_args(argv)
    spec = yaml.safe_load(a.series.read_text())
    jobs = [(column_name(c), run_column, c, k)
            for c, k in series.blocks(spec, "series", "cell")]
    series.run_missing(jobs, a.out, a.only, progress=lambda m: print(m, flush=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
