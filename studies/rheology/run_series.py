"""Run the simple-shear series of studies/rheology (README there): one LAMMPS shear cell per
(pressure, inertial number, seed) of series.yaml, each written to runs/<name>.nc as it ends;
a cell whose file exists is skipped, so a killed series resumes where it stopped.

    python studies/rheology/run_series.py [series.yaml] [--only NAME ...]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml
from chuteflow.lab import series
from chuteflow.lab.rheology import cell_name, kolmogorov_name, run_cell, run_kolmogorov

HERE = Path(__file__).parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("series", nargs="?", default=HERE / "series.yaml", type=Path)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--out", default=HERE / "runs", type=Path)
    a = ap.parse_args(argv)
    spec = yaml.safe_load(a.series.read_text())
    jobs = [(cell_name(c, k), run_cell, c, k)
            for c, k in series.blocks(spec, "series", "cell",
                                      ("inertial_numbers", "inertial_number"))]
    jobs += [(kolmogorov_name(c, k), run_kolmogorov, c, k)
             for c, k in series.blocks(spec, "kolmogorov", "kolmogorov_cell",
                                       ("mu_max", "mu_max"))]
    series.run_missing(jobs, a.out, a.only, progress=lambda m: print(m, flush=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
