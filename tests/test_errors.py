"""The seed-level variance and the split-half check (chuteflow.fit.seed_variance), on synthetic
profiles with a known seed-level scatter."""
import math

import numpy as np
import pytest
import xarray as xr
from chuteflow.__main__ import main
from chuteflow.fit import fits
from chuteflow.fit import seed_variance as errors

FIT = {"n_boot": 30, "bootstrap_seed": 0, "weighting": "floored", "smooth_bins": 5}


def synthetic_profile(sigma_s, n_seeds=8, n_windows=4, b=8.0, noise=0.02, seed=0):
    """Plug-parabola profiles whose beta varies from seed to seed by sigma_s (a seed-level
    structure), with independent window noise; tau = y (balance 0) plus noise."""
    rng = np.random.default_rng(seed)
    y = np.arange(-b + 0.5, b, 1.0)
    yg = np.linspace(-b, b, 65)
    rows, taus, seeds = [], [], []
    for s in range(1, n_seeds + 1):
        beta = 4.0 + rng.normal(0, sigma_s)
        base = fits.plug_parabola(y, b, 1.1, 0.6 / beta ** 2, beta)
        for _ in range(n_windows):
            rows.append(base + rng.normal(0, noise, len(y)))
            taus.append(yg * (1 + rng.normal(0, 0.05)))
            seeds.append(s)
    return xr.Dataset({"u_window": (("window", "y_bin"), np.array(rows)),
                       "tau_window": (("window", "y"), np.array(taus)),
                       "seed": (("window",), np.array(seeds))},
                      coords={"y_bin": y, "y": yg},
                      attrs={"half_width": b, "width": 2 * b, "tilt_deg": 0.0,
                             "title": "synthetic"})


def test_the_seed_level_scatter_is_recovered_and_absent_where_there_is_none():
    with_s = errors.seed_variance(errors.per_seed_values(synthetic_profile(0.6), FIT, 1.0))
    without = errors.seed_variance(errors.per_seed_values(synthetic_profile(0.0), FIT, 1.0))
    assert with_s["n_seeds"] == 8 and with_s["beta"]["dof_between"] == 7
    assert 0.25 < with_s["beta"]["sigma_s"] < 1.2          # 0.6 drawn; 7 degrees of freedom
    assert without["beta"]["sigma_s"] < 0.25
    # the window level is the same in both (same noise)
    assert with_s["beta"]["sigma_w"] == pytest.approx(without["beta"]["sigma_w"], rel=0.6)


def test_implied_error_falls_as_one_over_root_n():
    se2 = errors.implied_se(0.4, 0.8, 2, 3)
    se8 = errors.implied_se(0.4, 0.8, 8, 3)
    assert se2 == pytest.approx(math.sqrt((0.16 + 0.64 / 3) / 2))
    assert se8 == pytest.approx(se2 / 2)
    assert math.isnan(errors.implied_se(math.nan, 0.8, 2, 3))


def test_split_halves_agree_on_one_realisation_process():
    res = errors.split_half(synthetic_profile(0.3, seed=3), [[1, 2, 3, 4], [5, 6, 7, 8]],
                            FIT, 1.0, None)
    assert res["a"]["n_seeds"] == 4 and res["b"]["n_windows"] == 16
    assert all(abs(z) <= 2 for z in res["z"].values())
    assert res["agree"]


def test_unknown_seeds_and_bad_halves_are_refused(tmp_path, capsys):
    with pytest.raises(ValueError, match=r"none of seeds \[9\]"):
        errors.select_seeds(synthetic_profile(0.0), [9])
    assert main(["realisation-check", str(tmp_path / "x.nc"), "--halves", "1,2/2,3"]) == 2
    assert "two disjoint seed lists" in capsys.readouterr().err
    assert main(["realisation-check", str(tmp_path / "missing.nc"), "--halves", "1/2"]) == 2
    assert "missing.nc" in capsys.readouterr().err


def test_a_preset_nested_in_its_study_is_compared_with_the_nested_error():
    """The default preset's runs are the first windows of the campaign's seeds 1-2: preset
    and study share data, so their difference scatters less than two independent estimates
    would; errors.difference_se(nested=True) is that scatter (Monte Carlo of means)."""
    from chuteflow.fit.seed_variance import difference_se

    rng = np.random.default_rng(0)
    x = rng.normal(0.0, 1.0, (20000, 8))
    preset, study = x[:, :2].mean(1), x.mean(1)
    se_p, se_s = 1 / np.sqrt(2), 1 / np.sqrt(8)
    assert abs(np.std(preset - study) / difference_se(se_p, se_s, True) - 1) < 0.03
    assert difference_se(se_p, se_s, False) > 1.25 * np.std(preset - study)


def test_every_balanced_split_of_the_campaign_is_covered_by_the_variance_model():
    """All 35 splits of the margins campaign's 8 seeds at 2b = 16 and 44: the halves' beta
    differ by what the seed-level variance model says (rms z within 0.7-1.4), and at 2b = 10,
    where the seed level is largest against the windows', a model without it (window scatter
    only) is too small (rms z 1.3)."""
    import yaml
    from chuteflow.core.io import open_dataset
    from chuteflow.fit import seed_variance as errors
    from conftest import ROOT

    p_fit = yaml.safe_load((ROOT / "config/config.yaml").read_text())["fit"]
    var = open_dataset(ROOT / "data/seed_variance.nc")
    for w in (16, 44):
        prof = open_dataset(ROOT / f"studies/margins/profiles/w{w}_t0_lid_free.nc")
        z = errors.all_splits(prof, p_fit, var)["beta"]
        assert len(z) == 35 and 0.7 < np.sqrt(np.mean(z ** 2)) < 1.4
    prof = open_dataset(ROOT / "studies/margins/profiles/w10_t0_lid_free.nc")
    no_seed_level = var.copy()
    no_seed_level["beta_sigma_s"] = no_seed_level["beta_sigma_s"] * 0.0
    with_seed = np.sqrt(np.mean(errors.all_splits(prof, p_fit, var)["beta"] ** 2))
    without = np.sqrt(np.mean(errors.all_splits(prof, p_fit, no_seed_level)["beta"] ** 2))
    assert abs(with_seed - 1) < 0.15 and without > with_seed + 0.2
