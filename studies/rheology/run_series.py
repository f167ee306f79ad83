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
from chuteflow.rheology import cell_name, kolmogorov_name, run_cell, run_kolmogorov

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
            for inertial in block["inertial_numbers"]:
                cell = {**spec.get("cell", {}), **block.get("cell", {}),
                        "inertial_number": inertial, "seed": seed}
                contact = {**spec["contact"], **block.get("contact", {})}
                name = cell_name(cell, contact)
                path = a.out / f"{name}.nc"
                if (a.only and name not in a.only) or path.exists():
                    continue
                print(f"--- {name}", flush=True)
                run_cell(cell, contact, path, progress=lambda m: print(m, flush=True))
    for block in spec.get("kolmogorov", []):
        for seed in block["seeds"]:
            for mu_max in block["mu_max"]:
                cell = {**spec.get("kolmogorov_cell", {}), **block.get("cell", {}),
                        "mu_max": mu_max, "seed": seed}
                contact = {**spec["contact"], **block.get("contact", {})}
                name = kolmogorov_name(cell, contact)
                path = a.out / f"{name}.nc"
                if (a.only and name not in a.only) or path.exists():
                    continue
                print(f"--- {name}", flush=True)
                run_kolmogorov(cell, contact, path, progress=lambda m: print(m, flush=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
