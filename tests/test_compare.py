"""`python -m chuteflow compare`: two results side by side, on committed study folders."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
from chuteflow.core.io import ResultFileError
from chuteflow.pipeline import compare

ROOT = Path(__file__).resolve().parents[1]
MARGINS, RATE = ROOT / "studies" / "margins", ROOT / "studies" / "rate" / "V0.1"


def test_a_folder_against_itself_differs_by_nothing():
    res = compare.compare(MARGINS, MARGINS)
    assert [r["scene"] for r in res["rows"]] == [f"w{w}_t0_lid_free" for w in (10, 16, 28, 44)]
    assert res["chi2"] == 0.0 and res["dof"] == 8
    assert all(r["rms_du"] == 0.0 for r in res["rows"])


def test_two_folders_compare_the_scenes_both_hold_with_their_reported_errors():
    res = compare.compare(MARGINS, RATE)
    assert [r["scene"] for r in res["rows"]] == ["w10_t0_lid_free", "w16_t0_lid_free"]
    row = res["rows"][1]
    (a, ea), (b, eb) = row["a"]["beta"], row["b"]["beta"]
    assert row["z"]["beta"] == pytest.approx((b - a) / math.hypot(ea, eb))
    # the reported error (beta_err), not the bootstrap's sd (beta_se)
    from chuteflow.core.io import open_dataset

    path = ROOT / "studies" / "lammps" / "fits" / "w10_t0_lid_free.nc"
    f = open_dataset(path)
    assert float(f["beta_err"]) > float(f["beta_se"])
    assert compare.fit_values(path)["beta"][1] == float(f["beta_err"])
    assert res["chi2"] == pytest.approx(sum(r["z"][q] ** 2 for r in res["rows"]
                                            for q in ("beta", "delta_10")))


def test_two_fit_files_compare_as_two_scenes():
    res = compare.compare(MARGINS / "fits" / "w10_t0_lid_free.nc",
                          MARGINS / "fits" / "w16_t0_lid_free.nc")
    assert [r["scene"] for r in res["rows"]] == ["w10_t0_lid_free vs w16_t0_lid_free"]
    assert res["rows"][0]["z"]["beta"] > 3     # beta grows from 2b = 10 to 16


def test_folders_that_share_no_scene_are_refused_naming_what_each_holds(tmp_path):
    (tmp_path / "fits").mkdir()
    with pytest.raises(ResultFileError, match="share no scene.*B has none"):
        compare.compare(MARGINS, tmp_path)
    with pytest.raises(ResultFileError, match="neither a fit file nor a results folder"):
        compare.compare(MARGINS, tmp_path / "nothing")


def test_the_command_writes_its_table_and_figure(tmp_path):
    res = subprocess.run([sys.executable, "-m", "chuteflow", "compare", str(MARGINS), str(RATE),
                          "--out", str(tmp_path)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "| w16_t0_lid_free |" in res.stdout and "Joint χ²" in res.stdout
    assert (tmp_path / "compare.md").read_text().count("| w1") == 2
    assert (tmp_path / "compare.png").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "chuteflow", "compare", str(MARGINS),
                          str(tmp_path / "nope")], capture_output=True, text=True)
    assert bad.returncode == 2 and "error:" in bad.stderr


def test_two_columns_of_the_same_scenes_pair_by_width():
    # a lid campaign against the free-surface column: no scene name in common, the same bins
    res = compare.compare(MARGINS, ROOT / "studies" / "full_column")
    assert [r["scene"] for r in res["rows"]] == ["w28_t0_lid_free vs w28_t0_full_free",
                                                  "w44_t0_lid_free vs w44_t0_full_free"]
