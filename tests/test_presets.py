"""The presets table: cost from benchmark files, precision from fits and profiles,
projections from the runs' own costs; bad input names the file."""
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from chuteflow.__main__ import main
from chuteflow.pipeline import presets

ROOT = Path(__file__).resolve().parents[1]


def _bench(path: Path, s: float, cpu: float):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("s\th:m:s\tmax_rss\tcpu_time\n"
                    f"{s}\t0:00:00\t100\t{cpu}\n")


def _results(tmp_path: Path) -> Path:
    res = tmp_path / "results"
    (res / "runs").mkdir(parents=True)
    for seed in (1, 2):
        _bench(res / "benchmarks" / "simulate" / f"w16_t0_lid_free_s{seed}.tsv", 100.0, 90.0)
        xr.Dataset(attrs={"steps": 1000, "plate_speed": 0.05, "dt": 0.02,
                          "steady_travel": 20.0, "window_travel": 10.0}).to_netcdf(
            res / "runs" / f"w16_t0_lid_free_s{seed}.nc")
    _bench(res / "benchmarks" / "fit" / "w16_t0_lid_free.tsv", 10.0, 9.0)
    (res / "fits").mkdir()
    xr.Dataset({"beta": ("width", [4.6]), "beta_se": ("width", [0.24])},
               coords={"width": [16.0]}).to_netcdf(res / "fits" / "beta_vs_width.nc")
    (res / "profiles").mkdir()
    y = np.arange(-7.5, 8.0)
    xr.Dataset({"u": ("y_bin", 0.5 + 0.0 * y), "u_se": ("y_bin", 0.01 + 0.0 * y)},
               coords={"y_bin": y}).to_netcdf(res / "profiles" / "w16_t0_lid_free.nc")
    xr.Dataset({"u": ("y_bin", 0.52 + 0.0 * y)}, coords={"y_bin": y}).to_netcdf(
        tmp_path / "reference.nc")
    return res


def test_cost_uses_cpu_time_and_the_wall_span(tmp_path):
    res = _results(tmp_path)
    c = presets.cost(presets.benchmark_rows(res))
    assert c["core_hours"] == pytest.approx((90 + 90 + 9) / 3600)
    assert c["dem_core_hours"] == pytest.approx(180 / 3600)
    assert c["jobs"] == 3 and c["wall_seconds"] >= 100


def test_precision_reads_beta_and_the_u_error_against_the_reference(tmp_path):
    res = _results(tmp_path)
    p = presets.precision(res, tmp_path / "reference.nc")
    assert p["beta_se"] == [0.24]
    assert p["u_rms_error"] == pytest.approx(0.02)
    assert p["u_rms_error_se"] == pytest.approx(0.01)


def test_projection_scales_the_measured_cost_per_step(tmp_path):
    res = _results(tmp_path)
    # 0.09 s/step, 1000 steps per d, 20 d onset + 8 windows of 10 d = 100 d -> 9000 s a run
    pr = presets.project(res, seeds=10, windows=8, cores=(2, 16))
    assert pr["dem_core_hours"] == pytest.approx(10 * 9000 / 3600)
    assert pr["wall_seconds"][2] == pytest.approx(5 * 9000)
    assert pr["wall_seconds"][16] == pytest.approx(9000)   # one run is the floor


def test_overlay_sizes_of_the_shipped_presets():
    base = ROOT / "config" / "config.yaml"
    assert presets.overlay_size(ROOT / "config" / "paper.yaml", base) == (10, 8)
    assert presets.overlay_size(ROOT / "config" / "draft.yaml", base) == (1, 4)


def test_table_and_bad_input(tmp_path, capsys):
    res = _results(tmp_path)
    assert main(["presets-table", f"default={res}", "--reference",
                 str(tmp_path / "reference.nc"), "--project",
                 f"paper={ROOT / 'config' / 'paper.yaml'}",
                 "--base-config", str(ROOT / "config" / "config.yaml")]) == 0
    out = capsys.readouterr().out
    assert "| default | measured, 3 jobs |" in out and "| paper | projected" in out
    assert main(["presets-table", str(res)]) == 2
    assert "expected NAME=PATH" in capsys.readouterr().err
    assert main(["presets-table", f"x={tmp_path / 'nowhere'}"]) == 2
    assert "no benchmark files" in capsys.readouterr().err


def test_precision_reports_the_error_that_covers_another_realisation(tmp_path):
    """Where the fits carry a reported error (beta_err: bootstrap, between-seed, seed-level
    model) the table shows it, not the bootstrap's beta_se; a projection takes the
    seed-level variance model's error for its seeds and windows where it has the width."""
    from chuteflow.fit import seed_variance as errors

    res = _results(tmp_path)
    bw = res / "fits" / "beta_vs_width.nc"
    xr.Dataset({"beta": ("width", [4.6]), "beta_se": ("width", [0.12]),
                "beta_err": ("width", [0.31])}, coords={"width": [16.0]}).to_netcdf(bw)
    p = presets.precision(res, None)
    assert p["beta_se"] == [0.31] and p["error"] == "beta_err"
    var = tmp_path / "seed_variance.nc"
    xr.Dataset({"beta_sigma_s": ("width", [0.3]), "beta_sigma_w": ("width", [0.4])},
               coords={"width": [16.0]}).to_netcdf(var)
    assert presets.projected_beta_errors(p, 2, 10, 8, var) == [
        pytest.approx(errors.implied_se(0.3, 0.4, 10, 8))]
    # without a model (or a width it lacks): the real run's error over sqrt(seeds / 2)
    assert presets.projected_beta_errors(p, 2, 8, 8) == [pytest.approx(0.31 / 2)]
    assert main(["presets-table", f"default={res}", "--seed-variance",
                 str(tmp_path / "missing.nc")]) == 2
