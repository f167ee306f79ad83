"""Checks every result file must pass: its units parse (CF) and name their scale, and the CF
checker finds nothing of high or medium priority (used by test_workflow and
test_workflow_tradeoff)."""
import contextlib
import json
from pathlib import Path
from unittest import mock

import numpy as np
import xarray as xr
from chuteflow.core import io


def units_parse_and_name_their_scale(paths) -> int:
    """Assert the unit conventions on every variable of `paths`; return how many variables
    carry a unit_scale (so a caller can check the labels really are there)."""
    import cf_units

    scaled = 0
    for p in paths:
        ds = xr.open_dataset(p, engine=io.ENGINE)
        for name, v in ds.variables.items():
            if "units" not in v.attrs:
                continue  # cell bounds (checked by check_self_describing)
            u = v.attrs["units"]
            assert u in io.REAL_UNITS, (p, name, u)   # never "d" (days), "rho g d", ...
            cf_units.Unit(u)
            if "unit_scale" in v.attrs:
                scaled += 1
                assert u == "1" and v.attrs["unit_scale"] in io.SCALES, (p, name)
                if "unit_scale_si" in v.attrs:
                    cf_units.Unit(v.attrs["unit_scale_si"].split(" ", 1)[1])
            if "flag_values" in v.attrs:
                assert v.dtype == np.int8 and v.attrs["flag_meanings"], (p, name)
        for name in ds.data_vars:
            for suffix in io.UNCERTAINTY_SUFFIXES:
                stem = str(name)[:-len(suffix)]
                if str(name).endswith(suffix) and stem in ds.data_vars:
                    assert name in ds[stem].attrs["ancillary_variables"].split(), (p, name)
        ds.close()
    return scaled


@contextlib.contextmanager
def _geophysical_variables_once():
    """compliance-checker 6.1's CF checks ask for a file's geophysical variables 9 times and
    its cache never hits (`_find_geophysical_vars` looks the dataset up by object but stores
    it by its string), and each search is quadratic in the variables: 12 of the 16 s a profile
    file took. The files are opened read-only, so one search per file gives the same list."""
    from compliance_checker.cf import util as cfutil

    found, search = {}, cfutil.get_geophysical_variables

    def once(ds):
        if id(ds) not in found:
            found[id(ds)] = (ds, search(ds))   # keep ds so its id is not reused
        return list(found[id(ds)][1])

    with mock.patch.object(cfutil, "get_geophysical_variables", once):
        yield


def cf_report(path: Path, tmp_path: Path, fast: bool = True) -> dict:
    """The CF 1.11 checker's JSON report of one file."""
    from compliance_checker.runner import CheckSuite, ComplianceChecker

    CheckSuite.load_all_available_checkers()
    out = tmp_path / "cf.json"
    with _geophysical_variables_once() if fast else contextlib.nullcontext():
        ComplianceChecker.run_checker(str(path), ["cf:1.11"], 0, "normal",
                                      output_filename=str(out), output_format="json")
    return json.loads(out.read_text())["cf:1.11"]


def assert_cf_clean(path: Path, tmp_path: Path) -> None:
    res = cf_report(path, tmp_path)
    assert res["possible_points"] > 50, res   # the checker really ran its CF checks
    failed = [(r["name"], r["msgs"]) for key in ("high_priorities", "medium_priorities")
              for r in res[key] if r["value"][0] < r["value"][1]]
    assert failed == [], f"{path.name}: {failed}"
