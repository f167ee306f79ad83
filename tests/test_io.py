"""CF units and attributes are made in one place (io.write_dataset); bad units are refused."""
import numpy as np
import pytest
import xarray as xr
from chuteflow.core import io


def _ds(**over):
    data = {
        "beta": io.var(np.array([4.0, 5.0]), ("width",), "d", "shear-zone thickness"),
        "beta_se": io.var(np.array([0.2, 0.3]), ("width",), "d", "sd of beta"),
        "tau": io.var(np.array([1.0, 2.0]), ("width",), "rho g d", "shear stress"),
        "merged": io.var(np.array([0, 1]), ("width",), "flag", "1: layers merge"),
        "angle": io.var(np.array([17.0, 18.0]), ("width",), "degree", "friction angle"),
    }
    data.update(over)
    return xr.Dataset(data, coords={"width": io.var(np.array([10.0, 16.0]), ("width",), "d",
                                                    "bin width 2b", axis="X",
                                                    bounds="width_bounds")},
                      attrs=io.provenance("test", {}, 0.0))


def test_scales_become_cf_units_with_the_scale_named(tmp_path):
    ds = _ds()
    io.write_dataset(ds, tmp_path / "a.nc")
    back = io.open_dataset(tmp_path / "a.nc")
    assert back["beta"].attrs["units"] == "1"
    assert back["beta"].attrs["unit_scale"] == "d"
    assert back["beta"].attrs["unit_scale_si"] == "0.0025 m"
    assert "grain diameter" in back["beta"].attrs["unit_scale_meaning"]
    assert back["tau"].attrs["units"] == "1" and "unit_scale_si" not in back["tau"].attrs
    assert back["angle"].attrs["units"] == "degree" and "unit_scale" not in back["angle"].attrs
    assert back["beta"].attrs["ancillary_variables"] == "beta_se"
    assert back.attrs["Conventions"] == "CF-1.11"
    # the numbers are untouched; the caller's dataset keeps its call-site units
    np.testing.assert_array_equal(back["beta"].values, ds["beta"].values)
    assert ds["beta"].attrs["units"] == "d"
    assert io.unit_of(back["beta"]) == "d" and io.unit_of(back["merged"]) == io.FLAG
    assert io.check_self_describing(back) == []


def test_flags_are_int8_with_flag_values(tmp_path):
    io.write_dataset(_ds(), tmp_path / "a.nc")
    raw = xr.open_dataset(tmp_path / "a.nc", engine=io.ENGINE, decode_cf=False)
    assert raw["merged"].dtype == np.int8
    assert list(raw["merged"].attrs["flag_values"]) == [0, 1]
    assert raw["merged"].attrs["flag_meanings"] == "false true"
    with pytest.raises(ValueError, match="merged"):
        io.write_dataset(_ds(merged=io.var(np.array([0, 2]), ("width",), "flag", "x")),
                         tmp_path / "b.nc")


def test_coordinates_have_no_fill_value_and_bounds(tmp_path):
    io.write_dataset(_ds(), tmp_path / "a.nc")
    raw = xr.open_dataset(tmp_path / "a.nc", engine=io.ENGINE, decode_cf=False)
    assert "_FillValue" not in raw["width"].attrs
    np.testing.assert_allclose(raw["width_bounds"].values, [[7.0, 13.0], [13.0, 19.0]])


@pytest.mark.parametrize("bad", ["m", "rho g d^2", "sqrt(g d) ", "days", "m/s"])
def test_units_outside_the_scheme_are_refused_naming_the_variable(tmp_path, bad):
    with pytest.raises(ValueError, match=r"tau.*neither a CF unit"):
        io.write_dataset(_ds(tau=io.var(np.array([1.0, 2.0]), ("width",), bad, "tau")),
                         tmp_path / "a.nc")
    assert not (tmp_path / "a.nc").exists()


def test_every_scale_parses_to_a_dimensionless_unit_and_its_si_value_parses():
    cf_units = pytest.importorskip("cf_units")
    for symbol, (meaning, si) in io.SCALES.items():
        assert meaning
        if si is not None:
            value, unit = si.split(" ", 1)
            float(value)
            assert not cf_units.Unit(unit).is_dimensionless(), symbol
    for u in io.REAL_UNITS:
        cf_units.Unit(u)
    # why: UDUNITS reads a bare "d" as days, so it must never reach a file
    assert cf_units.Unit("d").is_convertible("s")
    assert "d" not in io.REAL_UNITS


def test_git_dirty_follows_code_configs_and_overlays_not_result_files(tmp_path):
    import subprocess

    from chuteflow.core import io as cio

    def git(*a):
        subprocess.run(["git", *a], cwd=tmp_path, check=True, capture_output=True)

    (tmp_path / "studies/x/post").mkdir(parents=True)
    (tmp_path / "studies/x/post/summary.csv").write_text("a\n")
    (tmp_path / "studies/x/fits").mkdir()
    (tmp_path / "studies/x/fits/w10.nc").write_text("a\n")
    (tmp_path / "studies/x/overlay.yaml").write_text("pack: {}\n")
    git("init", "-q")
    git("-c", "user.email=t@t", "-c", "user.name=t", "add", ".")
    git("-c", "user.email=t@t", "-c", "user.name=t", "commit", "-qm", "x")
    here = tmp_path / "studies/x/overlay.yaml"      # _git_state looks from this file's folder
    assert cio._git_state(here)["dirty"] is False
    (tmp_path / "studies/x/post/summary.csv").write_text("b\n")   # the reanalysis rewrites it
    (tmp_path / "studies/x/fits/w10.nc").write_text("b\n")       # collect.py rewrites it
    assert cio._git_state(here)["dirty"] is False
    (tmp_path / "studies/x/overlay.yaml").write_text("pack: {margin_widths: 3}\n")
    assert cio._git_state(here)["dirty"] is True


def test_a_write_that_fails_leaves_the_earlier_file_and_no_temporary(tmp_path):
    """What a crash in any stage's writer leaves: the previous good file, nothing else (the
    SIGKILL test in test_crash covers a killed DEM job; this covers every write_dataset)."""
    path = tmp_path / "fits" / "w8.nc"
    io.write_dataset(_ds(), path)
    before = path.read_bytes()
    (tmp_path / "fits" / f".{path.name}.tmp999.nc").write_bytes(b"left by a killed writer")
    with pytest.raises(RuntimeError, match="mid-write"), io.atomic_path(path) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("mid-write")
    assert path.read_bytes() == before
    assert sorted(p.name for p in path.parent.iterdir()) == ["w8.nc"]


def test_re_collecting_keeps_a_file_whose_values_did_not_move(tmp_path):
    # a study re-collected after one new run: unchanged files keep their bytes (git shows
    # nothing), a moved value is written, and outside the block every write rewrites
    path = tmp_path / "fits" / "w8.nc"
    io.write_dataset(_ds(), path)
    before = path.read_bytes()
    later = _ds()
    later.attrs.update(io.provenance("test", {}, 12.5))   # another time and wall time
    later.attrs["history"] = "a later collect"
    with io.keeping_unchanged_files():
        io.write_dataset(later, path)
        assert path.read_bytes() == before
        rounding = _ds(beta=io.var(np.array([4.0, 5.0 * (1 + 1e-9)]), ("width",), "d",
                                   "shear-zone thickness"))   # another machine's rounding
        io.write_dataset(rounding, path)
        assert path.read_bytes() == before
        moved = _ds(beta=io.var(np.array([4.0, 5.1]), ("width",), "d", "shear-zone thickness"))
        io.write_dataset(moved, path)
        assert path.read_bytes() != before
        assert float(xr.open_dataset(path)["beta"][1]) == 5.1
        fitted = _ds()
        fitted.attrs["alpha"] = 0.344
        io.write_dataset(fitted, path)
        fitted.attrs["alpha"] = 0.344 * (1 + 1e-9)   # a fitted attribute's rounding
        kept = path.read_bytes()
        io.write_dataset(fitted, path)
        assert path.read_bytes() == kept
        other = _ds()
        other.attrs["params_json"] = '{"fit": 1}'   # other settings: not the same result
        io.write_dataset(other, path)
        assert xr.open_dataset(path).attrs["params_json"] == '{"fit": 1}'
    again = path.read_bytes()
    io.write_dataset(_ds(), path)
    assert path.read_bytes() != again
    assert sorted(p.name for p in path.parent.iterdir()) == ["w8.nc"]
