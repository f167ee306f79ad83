"""Run the periodic columns of studies/periodic/series.yaml (README there), one netCDF per
run in runs/, skipping those that exist (a killed series resumes).

    python studies/periodic/run_series.py [series.yaml] [--only NAME ...] [--out DIR]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml
from chuteflow.periodic import column_name, run_column

HERE = Path(__file__).parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("series", nargs="?", default=HERE / "series.yaml", type=Path)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--out", default=HERE / "runs", type=Path)
    a = ap.parse_args(argv)
    spec = yaml.safe_load(a.series.read_text())
    a.out.mkdir(parents=True, exist_ok=True)
    for block in spec["series"]:
        for seed in block["seeds"]:
            cell = {**spec.get("cell", {}), **block["cell"], "seed": seed}
            contact = {**spec["contact"], **block.get("contact", {})}
            name = column_name(cell)
            path = a.out / f"{name}.nc"
            if (a.only and name not in a.only) or path.exists():
                continue
            print(f"--- {name}", flush=True)
            run_column(cell, contact, path, progress=lambda m: print(m, flush=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
