"""Reading and writing results: one engine (netcdf4), atomic writes, provenance.

Every dataset we write is self-describing (units and long_name on every variable
and coordinate) and carries its provenance as JSON strings in global attributes.
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import platform
import subprocess
from pathlib import Path

import numpy as np
import xarray as xr

ENGINE = "netcdf4"


class ResultFileError(RuntimeError):
    """A result file that is missing, truncated, or not what a stage expects."""


def _git_state(start: Path | None = None) -> dict:
    here = Path(start or __file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                                text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=here, capture_output=True, text=True,
                               timeout=10).stdout.strip() != ""
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "", False
    return {"commit": commit or "unknown", "dirty": dirty}


def versions() -> dict:
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in ("chuteflow", "pymunk", "numpy", "scipy", "xarray", "netCDF4", "snakemake"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "absent"
    return out


def provenance(stage: str, params: dict, wall_seconds: float, **extra) -> dict:
    """Global attributes recording where a dataset came from (DESIGN section 3)."""
    v = versions()
    git = _git_state()
    attrs = {
        "source": f"chuteflow {v.get('chuteflow', '?')} ({stage} stage)",
        "history": f"{_dt.datetime.now(_dt.timezone.utc).isoformat(timespec='seconds')}"
                   f" chuteflow {stage}",
        "stage": stage,
        "params_json": json.dumps(params, sort_keys=True, default=_json_default),
        "versions_json": json.dumps(v, sort_keys=True),
        "git_commit": git["commit"],
        "git_dirty": int(git["dirty"]),
        "host": platform.node(),
        "wall_seconds": float(wall_seconds),
        "Conventions": "CF-1.8",
    }
    for k, val in extra.items():
        if isinstance(val, (str, int, float)):
            attrs[k] = val
        else:  # structured values are stored as JSON strings, named <key>_json
            attrs[f"{k}_json"] = json.dumps(val, sort_keys=True, default=_json_default)
    return attrs


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o)}")


def check_self_describing(ds: xr.Dataset) -> list[str]:
    """Names of variables/coordinates lacking `units` or `long_name`."""
    missing = []
    for name, var in {**ds.coords, **ds.data_vars}.items():
        if "units" not in var.attrs or "long_name" not in var.attrs:
            missing.append(str(name))
    return missing


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """A hidden temporary name beside `path` (same suffix, so writers that choose the
    format from it work), renamed to `path` when the block ends without error and removed
    otherwise.  A crash mid-write therefore never leaves a complete-looking file, and a
    previous good file at `path` is only replaced once the new one is whole; temporaries
    left by a writer that was killed are removed first."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(f".{path.name}.tmp*"):
        stale.unlink(missing_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_dataset(ds: xr.Dataset, path: str | os.PathLike) -> None:
    """Write a self-describing dataset atomically (see atomic_path)."""
    missing = check_self_describing(ds)
    if missing:
        raise ValueError(f"refusing to write {path}: no units/long_name on {missing}")
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine=ENGINE)


def open_dataset(path: str | os.PathLike, stage: str | None = None,
                 require: tuple[str, ...] = ()) -> xr.Dataset:
    """Open a result file, failing with a message that names the file and the problem."""
    path = Path(path)
    if not path.exists():
        raise ResultFileError(f"{path}: file does not exist")
    if path.stat().st_size == 0:
        raise ResultFileError(f"{path}: file is empty (truncated or never finished)")
    try:
        ds = xr.open_dataset(path, engine=ENGINE)
        ds.load()
        ds.close()
    except Exception as exc:  # netCDF4/HDF5 raise many types; name the file instead
        raise ResultFileError(
            f"{path}: not a readable netCDF file ({type(exc).__name__}: {exc}); "
            "it may be truncated or foreign — delete it and rerun the rule that makes it"
        ) from None
    if stage is not None and ds.attrs.get("stage") != stage:
        raise ResultFileError(
            f"{path}: expected a chuteflow '{stage}' result, found stage="
            f"{ds.attrs.get('stage', '<none>')!r}")
    absent = [v for v in require if v not in ds.variables]
    if absent:
        raise ResultFileError(f"{path}: missing variables {absent} expected from a {stage} result")
    return ds


def params_of(ds: xr.Dataset) -> dict:
    return json.loads(ds.attrs.get("params_json", "{}"))


def scalar(value, units: str, long_name: str):
    """A self-describing 0-d variable spec."""
    return ((), value, {"units": units, "long_name": long_name})


def var(data, dims, units: str, long_name: str, **attrs):
    """A self-describing DataArray spec for xr.Dataset(...)."""
    return (dims, data, {"units": units, "long_name": long_name, **attrs})
