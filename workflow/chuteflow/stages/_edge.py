"""What every stage entry does around its science: time it, open inputs made by the
expected stage, log one line per result, stamp provenance and write atomically."""
from __future__ import annotations

import sys
import time

import xarray as xr

from ..core.io import open_dataset, provenance, write_dataset


def clock() -> float:
    """A start time for `finish` (the stage's wall time goes into its provenance)."""
    return time.perf_counter()


def read(path, stage: str | None, require: tuple[str, ...] = ()) -> xr.Dataset:
    """A result file of `stage` with the variables `require` (else a ResultFileError
    naming the file)."""
    return open_dataset(path, stage=stage, require=require)


def say(log, tag: str, message: str) -> None:
    """One log line, `[tag] message`, flushed (a job's log is read while it runs)."""
    print(f"[{tag}] {message}", file=log or sys.stderr, flush=True)


def finish(ds: xr.Dataset, stage: str, cfg: dict, t0: float, out_path, **extra) -> None:
    """Stamp provenance (wall time since `t0`, `extra` inputs) and write atomically."""
    ds.attrs.update(provenance(stage, cfg, time.perf_counter() - t0, **extra))
    write_dataset(ds, out_path)
