"""Tables stage entry: the report's widths table (results/tables/widths.csv, from the scenes'
fit files) and runs table (results/tables/runs.csv, from the run files' attributes and
overlaps; the run files are opened lazily, their records never read)."""
from __future__ import annotations

import csv
import os
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from ..claims.tables import run_row, width_row
from ..core.io import ENGINE, ResultFileError
from ._edge import read


def write_csv(rows: list[dict], path: str) -> None:
    """The rows as CSV (columns: the union in first-seen order), written atomically."""
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".tmp")
    with os.fdopen(fd, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, restval="")
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, out)


def run(fit_paths: list[str], run_paths: list[str], widths_out: str, runs_out: str) -> None:
    """Both tables of the report."""
    widths = [width_row(read(p, "fit", require=("beta", "delta_10", "u_inf")))
              for p in sorted(fit_paths)]
    runs = []
    for p in sorted(run_paths):
        ds = xr.open_dataset(p, engine=ENGINE)      # lazily: only attributes and overlaps
        if ds.attrs.get("stage") != "simulate" or "overlap_max" not in ds:
            ds.close()
            raise ResultFileError(f"{p}: expected a chuteflow 'simulate' run file with "
                                  "overlap_max, overlap_mean")
        runs.append(run_row(dict(ds.attrs), float(np.nanmax(ds["overlap_max"].values)),
                            float(np.nanmean(ds["overlap_mean"].values))))
        ds.close()
    write_csv(widths, widths_out)
    write_csv(runs, runs_out)
