"""`python -m chuteflow export`: a run's grains as extended XYZ, read back."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from chuteflow.core.io import ResultFileError
from chuteflow.pipeline import export


def _run_file(path, n_grains=5, n_samples=4):
    """A run file's grain records: every grain at every sample, moving down the chute."""
    rng = np.random.default_rng(0)
    rs, rg = np.meshgrid(np.arange(n_samples), np.arange(n_grains), indexing="ij")
    rs, rg = rs.ravel(), rg.ravel()
    n = len(rs)
    ds = xr.Dataset({
        "radius": ("grain", np.where(np.arange(n_grains) % 2, 0.6, 0.4)),
        "record_sample": ("record", rs), "record_grain": ("record", rg),
        "x": ("record", rs * 0.25 + rg.astype(float)), "y": ("record", rng.uniform(-3, 3, n)),
        "dx": ("record", np.full(n, 0.2)), "vx": ("record", rng.normal(0.05, 0.01, n)),
        "vy": ("record", rng.normal(0, 0.01, n)), "omega": ("record", rng.normal(0, 0.1, n)),
        "sample_travel": ("sample", 0.25 * (1 + np.arange(n_samples))),
        "sample_time": ("sample", 5.0 * (1 + np.arange(n_samples))),
    }, attrs={"plate_speed": 0.05, "half_width": 4.0, "title": "chuteflow DEM run test",
              "stage": "simulate"})
    ds.to_netcdf(path)
    return ds


def _read_extxyz(path):
    lines = path.read_text().splitlines()
    frames, i = [], 0
    while i < len(lines):
        n = int(lines[i])
        head = lines[i + 1]
        rows = [ln.split() for ln in lines[i + 2:i + 2 + n]]
        frames.append((head, rows))
        i += 2 + n
    return frames


def test_the_last_sample_is_exported_and_reads_back(tmp_path):
    ds = _run_file(tmp_path / "w8_t0_lid_free_s1.nc")
    dest = export.export(str(tmp_path / "w8_t0_lid_free_s1.nc"), str(tmp_path / "out"))
    assert dest.name == "w8_t0_lid_free_s1.extxyz"
    (head, rows), = _read_extxyz(dest)
    assert "Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3:omega:R:1:u:R:1:id:I:1" in head
    assert 'pbc="F F F"' in head and "travel=1 " in head
    last = ds["record_sample"].values == 3
    np.testing.assert_allclose([float(r[1]) for r in rows], ds["x"].values[last], atol=1e-6)
    np.testing.assert_allclose([float(r[4]) for r in rows],
                               ds["radius"].values[ds["record_grain"].values[last]])
    # u is the displacement over the plate's since the previous sample (0.2 / 0.25)
    np.testing.assert_allclose([float(r[9]) for r in rows], 0.8)
    assert {r[0] for r in rows} == {"S", "L"}


def test_every_nth_sample_keeps_the_last(tmp_path):
    _run_file(tmp_path / "run.nc", n_samples=7)
    dest = export.export(str(tmp_path / "run.nc"), str(tmp_path), every=3)
    assert [h.split("travel=")[1].split()[0] for h, _ in _read_extxyz(dest)] == [
        "0.25", "1", "1.75"]
    with pytest.raises(ValueError, match="--every"):
        export.export(str(tmp_path / "run.nc"), str(tmp_path), every=-2)


def test_a_scene_id_is_looked_up_and_a_missing_one_named(tmp_path):
    (tmp_path / "results" / "runs").mkdir(parents=True)
    _run_file(tmp_path / "results" / "runs" / "w8_t0_lid_free_s2.nc")
    assert export.run_path("w8_t0_lid_free_s2", str(tmp_path / "results")).exists()
    with pytest.raises(ResultFileError, match="w9_t0_lid_free_s2.*looked for"):
        export.run_path("w9_t0_lid_free_s2", str(tmp_path / "results"))


def test_the_command_writes_the_file_and_the_picture(tmp_path):
    _run_file(tmp_path / "run.nc")
    res = subprocess.run([sys.executable, "-m", "chuteflow", "export", str(tmp_path / "run.nc"),
                          "--out", str(tmp_path / "o"), "--picture", str(tmp_path / "g.png")],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "o" / "run.extxyz").exists() and (tmp_path / "g.png").stat().st_size > 5000
    bad = subprocess.run([sys.executable, "-m", "chuteflow", "export", "nope.nc", "--out",
                          str(tmp_path)], capture_output=True, text=True)
    assert bad.returncode == 2 and "no such run file: nope.nc" in bad.stderr
