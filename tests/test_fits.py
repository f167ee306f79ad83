"""Shear-zone fits: recover known parameters, flag merged layers, never fail silently."""
from pathlib import Path

import numpy as np
import pytest
from chuteflow.fit import fits, reported


@pytest.mark.parametrize("beta", [2.0, 5.0, 7.0])
def test_recovers_plug_parabola_parameters(beta):
    b = 14.0
    y = np.arange(-b + 0.5, b, 1.0)
    u = fits.plug_parabola(y, b, 1.05, 0.4 / beta ** 2, beta)
    r = fits.fit_shear_zone(y, u, b)
    assert r["beta"] == pytest.approx(beta, rel=1e-3)
    assert r["u_inf"] == pytest.approx(1.05, rel=1e-4)
    assert r["u_wall_lower"] == pytest.approx(0.65, abs=1e-3)
    assert not r["merged"]


def test_tilted_fit_gives_one_beta_per_wall():
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    u = fits.plug_parabola(y, b, 1.1, 0.02, 6.0, 0.05, 3.0)
    r = fits.fit_shear_zone(y, u, b, symmetric=False)
    assert r["beta_lower"] == pytest.approx(6.0, rel=1e-2)
    assert r["beta_upper"] == pytest.approx(3.0, rel=1e-2)


def test_merged_layers_are_bounded_and_flagged():
    b = 5.0
    y = np.arange(-4.5, 5.0, 1.0)
    u = 1.3 - 0.03 * y ** 2  # a parabola across the whole section: no plug
    r = fits.fit_shear_zone(y, u, b)
    # the two layers meet at the centre: beta = b exactly, the plug is the vertex
    assert r["beta"] == pytest.approx(b, rel=1e-6)
    assert r["u_inf"] == pytest.approx(1.3, rel=1e-6)
    assert r["merged"]


def test_too_few_points_is_a_clear_error():
    with pytest.raises(fits.FitError, match="finite points"):
        fits.fit_shear_zone(np.array([0.0, 1.0]), np.array([1.0, np.nan]), 5.0)


def test_bootstrap_interval_covers_truth():
    rng = np.random.default_rng(3)
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    truth = fits.plug_parabola(y, b, 1.05, 0.4 / 16, 4.0)
    windows = truth + rng.normal(0, 0.02, (12, len(y)))
    r = fits.bootstrap_fit(y, windows, b, np.repeat([1, 2, 3], 4), n_boot=100)
    assert r["beta_lo"] <= 4.0 <= r["beta_hi"]
    assert r["beta_hi"] - r["beta_lo"] < 3.0


@pytest.mark.parametrize("level", [0.1, float(np.exp(-1))])
def test_defect_width_of_a_parabolic_layer(level):
    """For u = U - U_s (beta - xi)^2 near the wall, the defect falls to `level` at
    xi = beta (1 - sqrt(level)) (fine bins, so u_wall is taken almost at the wall)."""
    b, beta, h = 10.0, 4.0, 0.02
    y = np.arange(-b + h / 2, b, h)
    u = fits.plug_parabola(y, b, 1.1, 0.5 / beta ** 2, beta)
    lo, up = fits.defect_width(y, u, b, level)
    expect = h / 2 + (beta - h / 2) * (1 - np.sqrt(level))
    assert lo == pytest.approx(expect, abs=0.01)
    assert up == pytest.approx(expect, abs=0.01)


def test_defect_width_per_wall_in_a_tilted_profile():
    b = 8.0
    y = np.arange(-7.75, 8.0, 0.5)
    u = fits.plug_parabola(y, b, 1.1, 0.02, 6.0, 0.05, 3.0)
    lo, up = fits.defect_width(y, u, b, 0.1, symmetric=False)
    assert lo > 1.5 * up  # the thicker layer at the lower wall is seen as thicker
    assert lo == pytest.approx(0.25 + 5.75 * (1 - np.sqrt(0.1)), abs=0.1)


def test_synthetic_control_fixed_shape_at_every_width():
    """A width-independent layer shape with an exponential tail, fitted like the DEM
    profiles: the plug-parabola beta grows with the width (the fit's own share of a
    trend), the shape-free widths do not. A compact layer (cubic) gives neither."""
    betas, d10, de = [], [], []
    for width in (16, 28, 44):
        b = width / 2
        y = np.arange(-b + 0.5, b, 1.0)
        u = 1.2 - 0.6 * np.exp(-(b - np.abs(y)) / 1.5)
        betas.append(fits.fit_shear_zone(y, u, b)["beta"])
        w = fits.defect_widths(y, u, b)
        d10.append(w["delta_10"])
        de.append(w["delta_e"])
    assert betas[-1] - betas[0] > 0.25
    assert max(d10) - min(d10) < 0.15
    assert max(de) - min(de) < 0.05
    cubic = []
    for width in (10, 16, 28, 44):
        b = width / 2
        y = np.arange(-b + 0.5, b, 1.0)
        u = 1.2 - 0.6 * np.clip(1 - (b - np.abs(y)) / 4.5, 0, None) ** 3
        cubic.append((fits.fit_shear_zone(y, u, b)["beta"], fits.defect_widths(y, u, b)["delta_10"]))
    assert np.ptp([c[0] for c in cubic]) < 0.1 and np.ptp([c[1] for c in cubic]) < 1e-9


def test_bootstrap_reports_shape_free_width_with_error():
    rng = np.random.default_rng(4)
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    truth = fits.plug_parabola(y, b, 1.05, 0.4 / 16, 4.0)
    windows = truth + rng.normal(0, 0.02, (12, len(y)))
    r = fits.bootstrap_fit(y, windows, b, np.repeat([1, 2, 3, 4], 3), n_boot=100)
    exact = fits.defect_widths(y, truth, b)["delta_10"]
    assert r["delta_10_se"] > 0
    assert abs(r["delta_10"] - exact) < 4 * r["delta_10_se"] + 0.05


def _exponential_layers(rng, n_seeds=2, n_windows=4, b=14.0):
    """Wall layers that are exponential (eq. 4-like), not parabolic, with noise five times
    larger at the walls than in the plug and a seed-level offset: a profile the
    plug-parabola cannot fit exactly."""
    y = np.arange(-b + 0.5, b, 1.0)
    dist = b - np.abs(y)
    true = 1.1 - 0.6 * np.exp(-dist / 3.0)
    sig = 0.01 + 0.05 * np.exp(-dist / 2.0)
    rows = []
    for _ in range(n_seeds):
        off = rng.normal(0, 0.5) * sig
        rows.append(true + off + rng.normal(0, 1, (n_windows, len(y))) * sig)
    return y, np.vstack(rows), b


def test_floored_fit_does_not_follow_its_weights_on_a_profile_it_cannot_fit():
    rng = np.random.default_rng(1)
    betas, variants, old, se, chi = [], [], [], [], []
    for r in range(20):
        y, U, b = _exponential_layers(rng)
        # the bootstrap error of a quarter of the replicas is enough (cost)
        f = fits.bootstrap_fit(y, U, b, np.repeat([1, 2], 4), True, 30 if r % 4 == 0 else 0, r,
                               weighting="floored")
        betas.append(f["beta"])
        if r % 4 == 0:
            se.append(f["beta_se"])
        chi.append(f["chi2_per_dof"])
        old.append(f["beta_window"])
        # the same estimator with the noise estimated otherwise: smoothing 3 or 9 bins,
        # or each bin's own window scatter under the floor (every other replica: cost)
        if r % 2 == 0:
            variants.append(fits.noise_variant_betas(y, U, b, True))
    betas, variants = np.array(betas), np.array(variants)
    assert f["chi2_per_dof_noise"] > 2 and np.allclose(chi, 1.0, atol=0.02)
    # the answer stays put whichever way the noise is estimated ...
    assert np.max(np.abs(variants - betas[::2, None]).mean(axis=0)) < 0.5 * np.mean(se)
    # ... while the old per-bin weights follow the noise: larger scatter between replicas
    assert np.std(old) > 1.3 * np.std(betas)
    # and the bootstrap error covers the replica-to-replica scatter
    assert 0.6 < np.std(betas) / np.mean(se) < 1.6


def test_equal_weight_fit_estimates_the_same_beta_at_every_number_of_windows():
    """Why fit.weighting defaults to equal weights.  On a profile the plug-parabola cannot fit
    (exponential layers, noise 6x larger at the walls), the floored fit's target moves with
    the number of windows n: even with the exact noise sigma/sqrt(n) and its floor, the noise-
    free profile's floored beta at n = 6 is not that at n = 32 (the weights shrink towards the
    walls' noise as n falls), so runs of few windows estimate a larger beta than a campaign.
    The equal-weight fit's target is one number, and with 6 noisy windows it finds it within
    its Monte Carlo error, scattering less than the floored fit (studies/margins/weighting.md
    measures +0.18 d at 2b = 44 for 2 seeds)."""
    rng = np.random.default_rng(7)
    b = 14.0
    y = np.arange(-b + 0.5, b, 1.0)
    dist = b - np.abs(y)
    true = 1.1 - 0.6 * np.exp(-dist / 3.0)
    sig = 0.01 + 0.05 * np.exp(-dist / 2.0)

    def floored_target(n):
        se = sig / np.sqrt(n)
        floor, _ = fits.misfit_floor(y, true, b, se, True)
        return fits.fit_shear_zone(y, true, b, np.hypot(se, floor), True)["beta"]

    target = fits.fit_shear_zone(y, true, b, None, True)["beta"]
    assert floored_target(6) - floored_target(32) > 0.2
    got = {w: [] for w in ("none", "floored")}
    for _ in range(40):
        U = true + rng.normal(0, 1, (6, len(y))) * sig
        for w, betas in got.items():
            betas.append(fits.fit_shear_zone(y, U.mean(0), b,
                                             fits.fit_errors(y, U, b, True, w)[0],
                                             True)["beta"])
    mc = np.std(got["none"], ddof=1) / np.sqrt(len(got["none"]))
    assert abs(np.mean(got["none"]) - target) < 3 * mc + 0.02
    assert np.mean(got["floored"]) - target > 0.15
    assert np.std(got["none"]) < np.std(got["floored"])


def test_equal_weight_fit_records_its_misfit_against_the_noise():
    """The default fit uses no weights but its file still says how far the model is from the
    data: chi2/dof against the pooled noise (> 1 on a profile it cannot fit) and the floor
    that would bring it to 1."""
    rng = np.random.default_rng(3)
    y, U, b = _exponential_layers(rng)
    f = fits.bootstrap_fit(y, U, b, np.repeat([1, 2], 4), True, 0, 0)
    assert f["weighting"] == "none"
    assert f["chi2_per_dof"] == f["chi2_per_dof_noise"] > 2
    se = fits.pooled_se(U, True)
    floored = fits.fit_shear_zone(y, U.mean(0), b, np.hypot(se, f["error_floor"]), True)
    assert f["error_floor"] > 0
    # the floor is what makes chi2/dof = 1 for the equal-weight fit's residuals
    model = fits.plug_parabola(y, b, f["u_inf"], f["us_lower"], f["beta_lower"],
                               f["us_upper"], f["beta_upper"])
    dof = len(y) - 3
    chi = np.sum((model - U.mean(0)) ** 2 / (se ** 2 + f["error_floor"] ** 2)) / dof
    assert abs(chi - 1.0) < 1e-3 and np.isfinite(floored["beta"])


def test_reported_values_are_what_the_fit_file_reports():
    """fits.reported_values (the studies' comparisons) on the widths campaign's committed
    profile gives the committed fit file's values and errors (seed_variance null there)."""
    from chuteflow.core.io import open_dataset
    from chuteflow.stages import reanalyse
    from conftest import ROOT

    cfg = reanalyse.merged_config([ROOT / "config/config.yaml", ROOT / "config/widths.yaml"])
    prof = open_dataset(ROOT / "studies/widths/profiles/w10_t0_lid_free.nc")
    f = open_dataset(ROOT / "studies/widths/fits/w10_t0_lid_free.nc")
    got = reported.reported_values(prof, cfg["fit"], None)
    # to 1e-6: the committed file was fitted on another machine, whose optimiser and BLAS
    # round differently in the ninth digit (seen on 2026-12-21)
    for q in ("beta", "delta_10", "u_inf", "momentum_balance"):
        assert got[q] == pytest.approx((float(f[q]), float(f[q + "_err"])), rel=1e-6)
    assert got["u_wall"][1] == pytest.approx(float(f["u_wall_err"]), rel=1e-6)


def test_the_fit_stage_reads_the_seed_variance_file_it_is_given(tmp_path):
    """The rule's input reaches the stage as an argument (not a path read from params): with
    the file, the few-seed error model is used; without it, it is absent."""
    import yaml
    from chuteflow.core.io import open_dataset
    from chuteflow.stages import fit as fit_stage

    root = Path(__file__).resolve().parents[1]
    cfg = yaml.safe_load((root / "config" / "config.yaml").read_text())
    prof = root / "studies" / "margins" / "profiles" / "w16_t0_lid_free.nc"
    p = {**cfg["fit"], "n_boot": 20}
    fit_stage.run_scene(str(prof), {"fit": p}, str(tmp_path / "with.nc"),
                        seed_variance=str(root / "data" / "seed_variance.nc"))
    fit_stage.run_scene(str(prof), {"fit": p}, str(tmp_path / "without.nc"))
    with_, without = open_dataset(tmp_path / "with.nc"), open_dataset(tmp_path / "without.nc")
    assert np.isfinite(float(with_["beta_se_model"]))
    assert np.isnan(float(without["beta_se_model"]))
