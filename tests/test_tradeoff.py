"""The trade study's bookkeeping: which points share a DEM run, what each run sees."""
import math

import numpy as np
import pytest
import yaml
from chuteflow.fit import fits
from chuteflow.tradeoff import analysis as tradeoff
from chuteflow.tradeoff import run as tradeoff_run
from conftest import ROOT

CFG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())

POINTS = [
    {"name": "default", "width": 16, "seeds": [1, 2]},
    {"name": "kernel", "width": 16, "seeds": [1, 2], "overrides": {"profile.kernel_width": 1.0}},
    {"name": "more_seeds", "width": 16, "seeds": [1, 2, 3]},
    {"name": "one_window", "width": 16, "seeds": [2], "windows": 1},
    {"name": "dt", "width": 16, "seeds": [1], "overrides": {"simulate.numerics.dt": 0.01}},
    {"name": "wide", "width": 44},
]


def test_analysis_only_points_share_the_dem_run():
    src = lambda name, s: tradeoff.run_source(POINTS, name, s)  # noqa: E731
    assert src("kernel", 1) == "default_s1" and src("kernel", 2) == "default_s2"
    assert src("one_window", 2) == "default_s2"
    assert src("more_seeds", 3) == "more_seeds_s3" and src("more_seeds", 1) == "default_s1"
    assert src("dt", 1) == "dt_s1"          # a DEM override: its own run
    assert src("wide", 1) == "wide_s1"      # another scene: its own run
    with pytest.raises(KeyError, match="does not run seed 5"):
        src("default", 5)


def test_run_ids_split_on_the_last_seed_suffix():
    assert tradeoff.split_run_id("margins_b_w44_s12") == ("margins_b_w44", 12)
    assert tradeoff.split_run_id("V_0.1_s1") == ("V_0.1", 1)


def test_dem_config_takes_wide_numerics_then_overrides():
    wide = CFG["simulate"]["wide_numerics"]
    c = tradeoff_run.dem_config({"name": "w", "width": 44}, CFG)
    assert c["simulate"]["numerics"]["dt"] == wide["dt"]
    assert "wide_numerics" not in c["simulate"]
    c = tradeoff_run.dem_config({"name": "w", "width": 44,
                                 "overrides": {"simulate.numerics.dt": 0.02}}, CFG)
    assert c["simulate"]["numerics"]["dt"] == 0.02
    c = tradeoff_run.dem_config({"name": "n", "width": 16}, CFG)
    assert c["simulate"]["numerics"] == CFG["simulate"]["numerics"]
    # a profile override never reaches the DEM sections
    c = tradeoff_run.dem_config({"name": "k", "width": 16,
                                 "overrides": {"profile.kernel_width": 9.0}}, CFG)
    assert set(c) == {"physics", "pack", "simulate"}


@pytest.mark.parametrize("key", ["simulate.numerics.dtt", "simulate.nosuch.dt", "fit.n_boot",
                                 "simulate.plate_speed.x"])
def test_bad_override_names_the_key(key):
    with pytest.raises(KeyError, match=key.replace(".", r"\.")):
        tradeoff_run.apply_overrides(CFG, {key: 1})


def test_lag1_detects_correlated_windows():
    rng = np.random.default_rng(0)
    seeds = np.repeat([1, 2, 3, 4], 25)
    white = rng.normal(size=100)
    assert abs(tradeoff._lag1(white, seeds)) < 0.3
    walk = np.concatenate([np.cumsum(rng.normal(size=25)) for _ in range(4)])
    assert tradeoff._lag1(walk, seeds) > 0.5


def test_two_level_bootstrap_is_not_degenerate_with_two_seeds():
    """With two seeds a seed-only bootstrap has 3 distinct resamples; resampling windows
    within seeds too must give an error of the size of the window scatter / sqrt(n)."""
    rng = np.random.default_rng(1)
    b, y = 8.0, np.arange(-7.5, 8.0, 1.0)
    true = fits.plug_parabola(y, b, 1.2, 0.02, 4.0)
    windows = true + rng.normal(scale=0.05, size=(6, len(y)))
    r = fits.bootstrap_fit(y, windows, b, [1, 1, 1, 2, 2, 2], True, 300, 0)
    single = [fits.fit_shear_zone(y, w, b)["beta"] for w in windows]
    expect = np.std(single, ddof=1) / math.sqrt(len(single))
    assert 0.4 * expect < r["beta_se"] < 2.5 * expect


def test_wide_bins_take_their_plate_speed_and_dt():
    from chuteflow import simulate
    sim = {"plate_speed": 0.05, "numerics": {"dt": 0.02, "iterations": 20},
           "wide_numerics": {"min_width": 40, "dt": 0.01, "plate_speed_scale": 2.0}}
    wide = simulate.scene_params(sim, 44)
    assert wide["plate_speed"] == 0.1 and wide["numerics"] == {"dt": 0.01, "iterations": 20}
    # an overlay's plate speed reaches the wide bins in the same proportion
    slow = simulate.scene_params({**sim, "plate_speed": 0.025}, 44)
    assert slow["plate_speed"] == 0.05
    narrow = simulate.scene_params(sim, 28)
    assert narrow["plate_speed"] == 0.05 and narrow["numerics"]["dt"] == 0.02
    assert "wide_numerics" not in wide and "wide_numerics" not in narrow


def test_window_trend_finds_a_drift_and_not_a_seed_offset():
    from chuteflow.tradeoff.analysis import window_trend
    rng = np.random.default_rng(1)
    order = np.tile(np.arange(6), 4)
    seeds = np.repeat([1, 2, 3, 4], 6)
    offsets = np.repeat([0.0, 2.0, -1.0, 5.0], 6)  # seed offsets must not read as a trend
    flat = offsets + rng.normal(0, 0.3, 24)
    s0, se0 = window_trend(flat, order, seeds)
    assert abs(s0) < 3 * se0
    drift = flat + 0.4 * order
    s1, se1 = window_trend(drift, order, seeds)
    assert s1 == pytest.approx(0.4, abs=3 * se1) and s1 > 5 * se1


def test_lammps_bins_take_the_stiffness_tier_of_their_width():
    from chuteflow import simulate
    tiers = [{"min_width": 24, "kn": 3.0e4, "dt": 2.9e-4}, {"min_width": 40, "kn": 5.0e4, "dt": 2.25e-4}]
    sim = {"engine": "lammps", "plate_speed": 0.05, "numerics": {"dt": 0.02},
           "lammps": {"kn": 1.0e4, "dt": 5e-4, "kt_ratio": 0.2857, "ranks": 2},
           "lammps_wide": tiers}
    got = {w: simulate.scene_params(sim, w)["lammps"] for w in (16, 24, 28, 44)}
    assert got[16] == sim["lammps"]                          # below every tier: the section's
    assert got[24]["kn"] == got[28]["kn"] == 3.0e4 and got[28]["dt"] == 2.9e-4
    assert got[44]["kn"] == 5.0e4 and got[44]["dt"] == 2.25e-4      # the largest tier that fits
    assert all(g["ranks"] == 2 and g["kt_ratio"] == 0.2857 for g in got.values())  # the rest kept
    assert "lammps_wide" not in simulate.scene_params(sim, 44)
    # a pymunk scene carries neither: editing them reruns only LAMMPS scenes
    pym = simulate.scene_params({**sim, "engine": "pymunk"}, 44)
    assert "lammps" not in pym and "lammps_wide" not in pym
