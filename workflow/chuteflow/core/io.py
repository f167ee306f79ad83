"""Reading and writing results: one engine (netcdf4), atomic writes, provenance.

Every dataset we write is self-describing (units and long_name on every variable
and coordinate) and carries its provenance as JSON strings in global attributes.

Units (CF-1.11, UDUNITS-2): the DEM and the paper measure everything in grain
units (lengths in d, times in sqrt(d/g), stresses in rho g d).  Such numbers are
dimensionless, so their `units` is "1" and three attributes name the scale:
`unit_scale` (the symbol, a key of SCALES), `unit_scale_meaning` and, where a
fixed SI value exists (the experiment's d = 2.5 mm, g = 9.81 m/s^2, grain density
2700 kg/m^3), `unit_scale_si` (value in SI = number x unit_scale_si).  Call sites
pass the scale symbol (or a real unit of REAL_UNITS, or "flag") as `units`;
write_dataset is the one place that turns it into CF attributes, and it refuses
any other unit string (a bare "d" would be read as days by every CF tool).
"""
from __future__ import annotations

import contextlib
import contextvars
import datetime as _dt
import json
import os
import platform
import subprocess
from pathlib import Path

import numpy as np
import xarray as xr

ENGINE = "netcdf4"
CONVENTIONS = "CF-1.11"
REFERENCES = ("O. Pouliquen and R. Gutfraind, Stress fluctuations and shear zones in "
              "quasistatic granular chute flows, Phys. Rev. E 53, 552 (1996)")

# Grain-unit scales: symbol -> (meaning, SI value or None).  The SI values are the
# experiment's: d = 2.5 mm, g = 9.81 m s-2, grain density rho_s = 2700 kg m-3; 2D
# masses, forces and energies are per unit length of rod.
SCALES = {
    "d": ("mean grain diameter d (2.5 mm in the experiment)", "0.0025 m"),
    "1/d^2": ("inverse square of the mean grain diameter, d-2", "160000 m-2"),
    "sqrt(d/g)": ("time scale sqrt(d/g)", "0.015964 s"),
    "sqrt(g d)": ("velocity scale sqrt(g d)", "0.15660 m s-1"),
    "sqrt(g/d)": ("rate scale sqrt(g/d)", "62.642 s-1"),
    "rho g d": (("stress scale rho g d, rho the measured bulk density of the band (the "
                 "file's rho_bulk_sim attribute, in units of the grain density)"), None),
    "rho_s g d": ("stress scale rho_s g d, rho_s the grain density (DEM units)", "66.218 Pa"),
    "rho_s g d^2": ("force scale rho_s g d^2 per unit rod length (DEM units)", "0.16554 N m-1"),
    "rho_s d^2": ("mass scale rho_s d^2 per unit rod length (DEM units)", "0.016875 kg m-1"),
    "rho_s d^3": ("mass times length, rho_s d^3 per unit rod length (DEM units)",
                  "4.21875e-05 kg"),
    "rho_s g d^3": ("energy scale rho_s g d^3 per unit rod length (DEM units)",
                    "0.00041386 J m-1"),
}
# Units that mean what they say (UDUNITS-2); "1" is a pure number (ratio, count, index).
REAL_UNITS = ("1", "degree", "s", "s-1")
FLAG = "flag"  # a 0/1 flag: stored as int8 with flag_values and flag_meanings
UNCERTAINTY_SUFFIXES = ("_se", "_lo", "_hi")  # linked to their variable (ancillary_variables)


class ResultFileError(RuntimeError):
    """A result file that is missing, truncated, or not what a stage expects."""


def _git_state(start: Path | None = None) -> dict:
    here = Path(start or __file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                                text=True, timeout=10).stdout.strip()
        # dirty: the code, the configs or a study's scripts and overlays differ from the
        # commit; result files being rewritten (a study's profiles, fits, post/) are not
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                                ":/workflow", ":/config", ":/Snakefile", ":/environment.txt",
                                ":/pyproject.toml", ":(top,glob)studies/**/*.py",
                                ":(top,glob)studies/**/*.yaml"],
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
    """Global attributes recording where a dataset came from: commit, params, versions, wall
    time (`python -m chuteflow provenance FILE` prints them)."""
    v = versions()
    git = _git_state()
    attrs = {
        "source": f"chuteflow {v.get('chuteflow', '?')} ({stage} stage)",
        "history": f"{_dt.datetime.now(_dt.UTC).isoformat(timespec='seconds')}"
                   f" chuteflow {stage}",
        "stage": stage,
        "params_json": json.dumps(params, sort_keys=True, default=_json_default),
        "versions_json": json.dumps(v, sort_keys=True),
        "git_commit": git["commit"],
        "git_dirty": int(git["dirty"]),
        "host": platform.node(),
        "wall_seconds": float(wall_seconds),
        "Conventions": CONVENTIONS,
        "references": REFERENCES,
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
    """Names of variables/coordinates lacking `units` or `long_name` (CF cell-bounds
    variables are part of their coordinate's metadata and carry neither)."""
    bounds = {v.attrs["bounds"] for v in ds.variables.values() if "bounds" in v.attrs}
    missing = []
    for name, var in {**ds.coords, **ds.data_vars}.items():
        if name in bounds:
            continue
        if "units" not in var.attrs or "long_name" not in var.attrs:
            missing.append(str(name))
    return missing


def unit_of(da: xr.DataArray) -> str:
    """What a call site passed as `units` for this variable (a scale symbol, a real unit
    or "flag"), also for a variable read back from a file: to copy a unit to a new file."""
    if "flag_values" in da.attrs:
        return FLAG
    return da.attrs.get("unit_scale", da.attrs["units"])


def _cf_units(name: str, v: xr.Variable) -> np.ndarray | None:
    """CF units in place: a scale symbol becomes "1" plus the scale attributes, a flag
    gets flag_values/flag_meanings (returns its int8 data); anything else is refused."""
    u = v.attrs.get("units")
    if u in SCALES:
        meaning, si = SCALES[u]
        v.attrs.update(units="1", unit_scale=u, unit_scale_meaning=meaning)
        if si is not None:
            v.attrs["unit_scale_si"] = si
    elif u == FLAG or "flag_values" in v.attrs:
        values = np.asarray(v.values)
        if not np.all(np.isin(values, (0, 1))):
            raise ValueError(f"{name}: a flag must be 0 or 1, got {np.unique(values)}")
        v.attrs.update(units="1", flag_values=np.array([0, 1], np.int8),
                       flag_meanings=v.attrs.get("flag_meanings", "false true"))
        v.encoding.pop("dtype", None)
        return values.astype(np.int8)
    elif u == "1" and "unit_scale" in v.attrs:
        pass  # read back from one of our files: already CF
    elif u not in REAL_UNITS:
        raise ValueError(f"{name}: units {u!r} is neither a CF unit we use {REAL_UNITS} nor "
                         f"a grain-unit scale of chuteflow.core.io.SCALES {sorted(SCALES)}")
    return None


def _cell_bounds(centres: np.ndarray) -> np.ndarray:
    """Bounds (n, 2) of contiguous cells from their centres (midpoints between centres,
    the end cells as wide as their neighbours)."""
    c = np.asarray(centres, float)
    if c.ndim != 1 or len(c) < 2:
        raise ValueError("cell bounds need at least two cell centres")
    mid = 0.5 * (c[1:] + c[:-1])
    edges = np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])
    return np.stack([edges[:-1], edges[1:]], axis=1)


def to_cf(ds: xr.Dataset) -> xr.Dataset:
    """A CF-1.11 copy of a dataset as the stages build it (docs/reference.md "Results map"): CF units
    with their scale, int8 flags, `ancillary_variables` from each x_se/x_lo/x_hi to x,
    cell bounds for coordinates that name a missing `bounds` variable, no _FillValue
    on coordinates."""
    ds = ds.copy(deep=False)  # new attrs/encoding dicts: the caller's dataset is untouched
    for name in list(ds.variables):
        flag = _cf_units(str(name), ds.variables[name])
        if flag is not None:
            ds[name] = ds[name].variable.copy(data=flag)
    for name in list(ds.data_vars):
        for suffix in UNCERTAINTY_SUFFIXES:
            stem = str(name)[:-len(suffix)]
            if str(name).endswith(suffix) and stem in ds.data_vars:
                attrs = ds.variables[stem].attrs
                have = attrs.get("ancillary_variables", "").split()
                if str(name) not in have:
                    attrs["ancillary_variables"] = " ".join([*have, str(name)])
    for name in list(ds.coords):
        bounds = ds.variables[name].attrs.get("bounds")
        if bounds and bounds not in ds.variables:
            ds[bounds] = ((ds[name].dims[0], "nv"), _cell_bounds(ds[name].values))
        ds.variables[name].encoding["_FillValue"] = None
        if bounds:
            ds.variables[bounds].encoding["_FillValue"] = None
    return ds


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


# Attributes that say when, where and how fast a file was made, not what it holds
VOLATILE_ATTRS = ("history", "git_commit", "git_dirty", "host", "wall_seconds",
                  "versions_json")
_KEEP_UNCHANGED = contextvars.ContextVar("keep_unchanged", default=False)


@contextlib.contextmanager
def keeping_unchanged_files():
    """Within this block write_dataset leaves a file alone whose new content equals the old
    but for VOLATILE_ATTRS: a study re-collected after one new run rewrites (and git shows)
    only the files whose values moved."""
    token = _KEEP_UNCHANGED.set(True)
    try:
        yield
    finally:
        _KEEP_UNCHANGED.reset(token)


def same_content(a: str | os.PathLike, b: str | os.PathLike, rtol: float = 1e-6) -> bool:
    """Two result files with the same variables, coordinates and attributes (but for
    VOLATILE_ATTRS), numbers equal to `rtol`: a fit re-run on another machine differs in the
    ninth digit (its optimiser's and BLAS's rounding), which is not a moved value."""
    try:
        with xr.open_dataset(a, engine=ENGINE) as x, xr.open_dataset(b, engine=ENGINE) as y:
            x, y = x.load(), y.load()
    except Exception:  # noqa: BLE001 - an unreadable old file is replaced, never kept
        return False
    if not _same_attrs(*({k: v for k, v in d.attrs.items() if k not in VOLATILE_ATTRS}
                         for d in (x, y))):
        return False
    if set(x.variables) != set(y.variables):
        return False
    for name, u in x.variables.items():
        v = y.variables[name]
        if (u.dims != v.dims or u.shape != v.shape or u.dtype != v.dtype
                or not _same_attrs(u.attrs, v.attrs)):
            return False
        if np.issubdtype(u.dtype, np.inexact):   # floats to rtol; counts and flags exactly
            if not np.allclose(u.values, v.values, rtol=rtol, atol=0.0, equal_nan=True):
                return False
        elif not np.array_equal(u.values, v.values):
            return False
    return True


def _same_attrs(a: dict, b: dict, rtol: float = 1e-6) -> bool:
    """Attribute dictionaries equal: float values (a fitted alpha kept as an attribute) to
    `rtol`, array values (flag_values) element-wise, the rest exactly."""
    def same(x, y):
        x, y = np.asarray(x), np.asarray(y)
        if x.dtype.kind == "f" and y.dtype.kind == "f":
            return x.shape == y.shape and bool(np.allclose(x, y, rtol=rtol, atol=0.0,
                                                           equal_nan=True))
        return bool(np.array_equal(x, y))
    return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)


def write_dataset(ds: xr.Dataset, path: str | os.PathLike) -> None:
    """Write a self-describing dataset atomically (see atomic_path), in CF (see to_cf)."""
    missing = check_self_describing(ds)
    if missing:
        raise ValueError(f"refusing to write {path}: no units/long_name on {missing}")
    try:
        ds = to_cf(ds)
    except ValueError as exc:
        raise ValueError(f"refusing to write {path}: {exc}") from None
    keep = _KEEP_UNCHANGED.get() and Path(path).exists()
    try:
        with atomic_path(path) as tmp:
            ds.to_netcdf(tmp, engine=ENGINE)
            if keep and same_content(tmp, path):
                raise _Unchanged   # nothing moved: the old file (and its provenance) stays
    except _Unchanged:
        pass


class _Unchanged(Exception):
    """write_dataset's new file equals the old one (keeping_unchanged_files)."""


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
    except Exception as exc:  # noqa: BLE001 - netCDF4/HDF5 raise many types; name the file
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
    """A self-describing 0-d variable spec; `units` as for var()."""
    return ((), value, {"units": units, "long_name": long_name})


def var(data, dims, units: str, long_name: str, **attrs):
    """A self-describing DataArray spec for xr.Dataset(...).

    `units` is a grain-unit scale symbol of SCALES ("d", "sqrt(d/g)", "rho g d", ...), a
    real unit of REAL_UNITS ("1", "degree", "s", "s-1") or FLAG; write_dataset turns it
    into CF attributes.  Extra CF attributes (axis, bounds, flag_meanings) pass through.
    """
    return (dims, data, {"units": units, "long_name": long_name, **attrs})
