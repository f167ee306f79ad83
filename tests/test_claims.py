"""The claims table's width-trend verdict: a weighted slope with an honest error."""
import numpy as np
import pytest
from chuteflow.claims.verdicts import width_slope


def test_width_slope_recovers_a_line_and_its_error():
    w = np.array([10.0, 16.0, 28.0, 44.0])
    se = np.array([0.2, 0.2, 0.2, 0.2])
    slope, slope_se = width_slope(w, 3.0 + 0.1 * w, se)
    assert slope == pytest.approx(0.1, abs=1e-9)
    # exact data: the error is the errors' own, sigma / sqrt(sum (w - mean w)^2)
    assert slope_se == pytest.approx(0.2 / np.sqrt(np.sum((w - w.mean()) ** 2)), rel=1e-6)


def test_width_slope_error_grows_with_scatter_beyond_the_errors():
    w = np.array([10.0, 16.0, 28.0, 44.0])
    se = np.full(4, 0.1)
    _, tight = width_slope(w, np.array([5.0, 5.0, 5.0, 5.0]), se)
    s, loose = width_slope(w, np.array([5.0, 6.0, 4.0, 5.5]), se)
    assert loose > 3 * tight
    assert abs(s) < 2 * loose


# --- each claim's verdict on hand-made inputs --------------------------------------------
import math  # noqa: E402

import xarray as xr  # noqa: E402
from chuteflow.claims import stage as claims  # noqa: E402
from chuteflow.claims import verdicts  # noqa: E402
from chuteflow.core.config import STAGE_MODULES, engine_modules  # noqa: E402


def beta_table(beta, se, d10=None, widths=(10, 16, 28, 44)):
    w = np.array(widths, float)
    data = {"beta": ("width", np.array(beta, float)), "beta_se": ("width", np.array(se, float)),
            "merged": ("width", np.zeros(len(w), int)), "steady": ("width", np.ones(len(w), int))}
    if d10 is not None:
        data["delta_10"] = ("width", np.array(d10, float))
        data["delta_10_se"] = ("width", np.array(se, float))
    return xr.Dataset(data, coords={"width": w})


def profile(width, tilt=0.0, variant="free", mb=0.0, mb_se=0.01, flux_ok=1, excluded="none"):
    return xr.Dataset({"momentum_balance": ((), mb), "momentum_balance_se": ((), mb_se),
                       "flux_check": ((), flux_ok), "wall_friction_angle_deg": ((), 17.0)},
                      attrs={"width": width, "tilt_deg": tilt, "variant": variant,
                             "half_width": width / 2, "seeds_excluded": excluded})


def fit(width, tilt=0.0, variant="free", uw=0.6, beta_lo=4.0, beta_up=4.0, steady=1):
    return xr.Dataset({k: ((), v) for k, v in dict(
        u_wall_lower=uw, u_wall_upper=uw, u_wall_lower_se=0.01, u_wall_upper_se=0.01,
        beta=0.5 * (beta_lo + beta_up), beta_se=0.2, beta_lower=beta_lo, beta_upper=beta_up,
        profile_steady=steady).items()}, attrs={"width": width, "tilt_deg": tilt,
                                                "variant": variant})


def test_verdict_agrees_differs_or_says_it_is_undecided():
    assert verdicts.verdict(5.5, 0.1, "beta").startswith("agrees")       # within 20% of 5
    assert verdicts.verdict(7.0, 0.1, "beta").startswith("differs by +2")
    # 7.0 +- 2 x 1.1 reaches into the tolerance and beyond it: not a verdict yet, and the
    # seeds that would decide it: the interval must shrink to the edge at 6.0 (x 4.84)
    v = verdicts.verdict(7.0, 1.1, "beta", n_seeds=2)
    assert v.startswith("undecided at 2 seeds") and "≈ 10 seeds would decide" in v
    # on the tolerance's edge (6.001 against 6.0) no practical number of seeds decides it
    v = verdicts.verdict(6.001, 0.1, "beta", n_seeds=8)
    assert v.startswith("undecided at 8 seeds") and "no practical number of seeds" in v
    assert verdicts.verdict(5.1, 0.2, "alpha") .startswith("differs")
    assert verdicts.verdict(math.nan, 0.1, "beta") == "not measured"


def test_a_verdict_the_seed_halves_do_not_share_is_undecided():
    import xarray as xr

    def fit(per_seed, err=0.1):
        per = np.asarray(per_seed, float)
        return xr.Dataset({"beta": ((), per.mean()), "beta_err": ((), err),
                           "beta_per_seed": (("seed",), per)}, attrs={"n_seeds": len(per)})

    # first half near the paper's 5 d, second half far above: the whole says "differs"
    split = verdicts.split_verdict(fit([5.0, 5.2, 5.1, 5.1, 7.9, 8.1, 8.0, 8.0]), "beta", "beta")
    assert split.startswith("undecided at 8 seeds") and "halves read agrees / differs" in split
    same = verdicts.split_verdict(fit([8.0, 8.2, 7.9, 8.1, 8.0, 8.1, 7.9, 8.2]), "beta", "beta")
    assert same.startswith("differs") and same.endswith("both seed halves agree")


def test_width_trend_flags_growth_and_accepts_a_flat_width_dependence():
    grows = claims.width_trend(beta_table([3.0, 4.9, 6.4, 7.8], [0.2] * 4), "beta", "beta")
    assert grows.verdict.startswith("differs: grows by +")
    assert grows.ours == pytest.approx(4.6, abs=0.6)
    flat = claims.width_trend(beta_table([5.0, 5.1, 4.9, 5.0], [0.2] * 4), "beta", "beta")
    assert flat.verdict == "agrees (width-independent)"
    assert claims.width_trend(beta_table([5.0] * 4, [0.2] * 4), "delta_10", "d") is None


def test_mean_beta_gives_no_verdict_across_widths():
    row = claims.beta_mean(beta_table([3.0, 4.9, 6.4, 7.8], [0.2] * 4))
    assert "no verdict" in row.verdict and row.ours == pytest.approx(5.525)


def test_momentum_balance_names_the_bins_outside_or_undecided():
    profs = [profile(16, mb=0.02, mb_se=0.004), profile(44, mb=-0.12, mb_se=0.01)]
    row = claims.momentum_vertical(profs)
    assert row.ours == pytest.approx(0.12) and row.verdict.startswith("exceeds 3% at 2b = 44:")
    ok = claims.momentum_vertical([profile(16, mb=0.02, mb_se=0.004)])
    assert ok.verdict.startswith("within 3% at every width")
    # -4.5 +- 2.1%: the interval straddles 3%, which more windows must decide
    open_ = claims.momentum_vertical([profile(16, mb=0.005, mb_se=0.01),
                                      profile(44, mb=-0.045, mb_se=0.021)])
    assert open_.verdict.startswith("undecided at 2b = 44 (±2 se straddle 3%)")
    # with its seeds known, how many would decide it: ±2 se must clear the 3% edge
    # (11 seeds at -3.5 +- 1.5%, the campaign's 2b = 44: 11 x (0.03/0.005)^2 = 396)
    camp = profile(44, mb=-0.035, mb_se=0.015)
    camp.attrs["seeds"] = ",".join(str(i) for i in range(1, 12))
    assert "-0.035±0.015 (11 seeds; ≈ 396 would decide)" in claims.momentum_vertical([camp]).verdict
    # a value inside 3% whose interval reaches beyond it is not decided either
    inside = claims.momentum_vertical([profile(28, mb=-0.026, mb_se=0.017)])
    assert inside.verdict.startswith("undecided at 2b = 28")
    nan = claims.momentum_vertical([profile(28, mb=-0.01, mb_se=float("nan"))])
    assert nan.verdict.startswith("undecided at 2b = 28")
    assert claims.momentum_tilted(profs) is None


def test_momentum_balance_takes_the_error_that_covers_another_realisation():
    """A 2-seed run's profile error (its windows and two seeds) understates what another
    realisation gives; the verdict uses the fit file's reported error where there is one.
    The default reproduction of 2026-12-15 read "exceeds 3% at 2b = 28" from -6.4 +- 0.6%,
    whose reported error (seed-level variance model) is 3.8%."""
    prof = profile(28, mb=-0.064, mb_se=0.006)
    assert claims.momentum_vertical([prof]).verdict.startswith("exceeds 3% at 2b = 28")
    f = fit(28)
    f["momentum_balance_err"] = ((), 0.038)
    row = claims.momentum_vertical([prof], {(28.0, 0.0, "free"): f})
    assert row.verdict.startswith("undecided at 2b = 28") and "-0.064±0.038" in row.verdict
    assert row.uncertainty == pytest.approx(0.038)
    # a smaller fit error never shrinks the profile's, and a missing profile error is filled
    f["momentum_balance_err"] = ((), 0.001)
    assert "±0.006" in claims.momentum_vertical([prof], {(28.0, 0.0, "free"): f}).verdict
    nan = profile(28, mb=-0.01, mb_se=float("nan"))
    f["momentum_balance_err"] = ((), 0.004)
    assert claims.momentum_vertical([nan], {(28.0, 0.0, "free"): f}).verdict.startswith(
        "within 3%")


def test_the_band_budget_shows_the_error_that_covers_another_realisation():
    # the walls' share of the band's weight with the fit file's reported error (seed-level
    # variance model) where there is one; the profile's own (2 seeds x 3 windows) otherwise
    prof = profile(44)
    prof["budget_wall"], prof["budget_wall_se"] = ((), -0.968), ((), 0.004)
    prof["budget_closure"] = ((), 1e-9)
    prof["cut_sigma_x_lower"], prof["cut_sigma_x_upper"] = ((), 71.0), ((), 70.4)
    assert "0.968 ± 0.004" in claims.band_budget([prof]).verdict
    f = fit(44)
    f["budget_wall_err"] = ((), 0.021)
    row = claims.band_budget([prof], {(44.0, 0.0, "free"): f})
    assert "0.968 ± 0.021" in row.verdict and "+0.60 ρgd" in row.verdict
    assert row.ours == pytest.approx(0.032) and row.uncertainty == pytest.approx(0.021)


def test_wall_slip_refuses_an_unsteady_profile_and_reports_missing_variants():
    fby = {(16.0, 0.0, "free"): fit(16, uw=0.57)}
    assert claims.wall_slip(fby, 16.0, "free").verdict.startswith("agrees")
    assert claims.wall_slip(fby, 16.0, "blocked").verdict == "not simulated"
    bad = {(16.0, 0.0, "free"): fit(16, uw=0.57, steady=0)}
    assert "not a valid measurement" in claims.wall_slip(bad, 16.0, "free").verdict


def test_asymmetry_must_grow_with_tilt():
    grow = {(16.0, t, "free"): fit(16, t, beta_lo=4 + a, beta_up=4.0)
            for t, a in ((0, 0.0), (33, 3.8), (45, 5.4))}
    assert claims.asymmetry(grow, 16.0).verdict.startswith("agrees")
    shrink = {(16.0, t, "free"): fit(16, t, beta_lo=4 + a, beta_up=4.0)
              for t, a in ((0, 0.0), (33, 5.0), (45, 2.0))}
    assert claims.asymmetry(shrink, 16.0).verdict.startswith("differs")


def test_excluded_and_unsteady_runs_are_listed():
    profs = [profile(16, excluded="seed 2: jammed"), profile(44, flux_ok=0)]
    assert claims.excluded_runs(profs).verdict == "2b = 16 (seed 2: jammed)"
    assert claims.unsteady_profiles(profs).verdict == "2b = 44"


def test_the_paper_values_live_in_one_table():
    assert verdicts.PAPER["alpha"][0] == 0.43 and verdicts.PAPER["dtau"][0] == 0.9
    par = xr.Dataset({"alpha": ((), 0.54), "alpha_se": ((), 0.06)})
    assert claims.model_parameter(par, "alpha", "alpha").paper == "0.43"


def test_stage_code_versions_follow_the_imports():
    # figures imports fits and model (and the drawing modules): changing them reruns figures
    assert {"figures/stage.py", "figures/registry.py", "claims/paper.py", "claims/verdicts.py",
            "figures/common.py", "figures/kinematics.py", "figures/stresses.py",
            "figures/theory.py", "figures/studies.py", "fit/fits.py", "theory/model.py"} <= set(STAGE_MODULES["figures"])
    assert "core/io.py" not in STAGE_MODULES["figures"]
    # a job's cluster resources (resources.py) and config checks rerun no stage
    assert not any({"pipeline/resources.py", "core/config.py"} & set(m) for m in STAGE_MODULES.values())
    # the claims table is its own stage: a claim's code reruns no figure
    assert {"claims/stage.py", "claims/checks.py"} <= set(STAGE_MODULES["claims"])
    assert not {"claims/stage.py", "claims/checks.py"} & set(STAGE_MODULES["figures"])
    # simulate fits single windows for a precision target (shearzone, lsq), never the fit
    # stage's own module: editing fits.py reruns fits, not the DEM
    pymunk_run = {
        "core/scene.py", "core/shearzone.py", "core/lsq.py", "core/stats.py",
        "engines/__init__.py", "engines/contract.py", "engines/guards.py",
        *(f"engines/pymunk/{m}.py" for m in ("__init__", "chute", "export", "geometry", "params")),
        *(f"simulate/{m}.py" for m in ("__init__", "checkpoint", "column", "driver", "lid",
                                       "runfile", "sampling", "steady"))}
    assert set(engine_modules("simulate", "pymunk")) == pymunk_run
    # a LAMMPS run executes its engine besides: editing it reruns LAMMPS runs only
    lammps_run = set(engine_modules("simulate", "lammps"))
    assert pymunk_run < lammps_run and all(m.startswith("engines/lammps/") or m == "simulate/mpirun.py"
                                           for m in lammps_run - pymunk_run)
    assert "fit/fits.py" not in STAGE_MODULES["simulate"]


def test_theories_are_judged_on_the_asymmetry_itself():
    from chuteflow.fit.fits import plug_parabola
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    dem = plug_parabola(y, b, 1.1, 0.02, 6.0, 0.05, 3.0)      # beta_lower - beta_upper = 3
    eyring = plug_parabola(y, b, 1.1, 0.02, 5.5, 0.05, 3.0)   # close to it
    ngf = plug_parabola(y, b, 1.1, 0.03, 4.0, 0.03, 4.0)      # symmetric: misses it
    pred = xr.Dataset({"y_bin": (("scene", "k"), [y]), "u_dem": (("scene", "k"), [dem]),
                       "u_model": (("scene", "k"), [eyring]), "width": ("scene", [16.0]),
                       "tilt_deg": ("scene", [45.0])}, coords={"scene": ["w16_t45_lid_free"]})
    ng = xr.Dataset({"u_ngf": (("scene", "k"), [ngf])}, coords={"scene": ["w16_t45_lid_free"]})
    row = claims.theory_asymmetry(pred, ng)
    assert row.verdict.startswith("eq. 4")
    assert row.ours == pytest.approx(0.5, abs=0.05)
    assert "DEM +3.0 d" in row.verdict and "NGF 3.00 d" in row.verdict


def _walls(p, mu_lo, mu_up, se):
    return p.assign(wall_mu_lower=((), mu_lo), wall_mu_upper=((), mu_up),
                    wall_mu_lower_se=((), se), wall_mu_upper_se=((), se))


def test_wall_friction_is_judged_per_width_with_its_standard_error():
    from chuteflow.claims.paper import wall_friction
    profs = [_walls(profile(10), 0.31, 0.31, 0.002), _walls(profile(44), 0.29, 0.29, 0.002)]
    rows = wall_friction(profs)
    assert [r.claim.split("2b = ")[1].split(",")[0] for r in rows] == ["10", "44"]
    deg = math.degrees(math.atan(0.31))
    assert rows[0].ours == pytest.approx(deg)
    # the standard error of the angle, not the spread of a trend across widths
    assert rows[0].uncertainty == pytest.approx(
        math.degrees(0.5 * math.hypot(0.002, 0.002) / (1 + 0.31 ** 2)))
    assert rows[0].ours != rows[1].ours


def test_an_undecided_verdict_also_says_how_far_from_the_paper_it_lies():
    # the wall slip: far from the paper's value in its errors, but on the tolerance's edge
    v = verdicts.verdict(0.5085, 0.006, "slip_free", 8)
    assert v.startswith("undecided") and "15 se from the paper's value" in v


def test_the_concentration_layer_has_an_error_and_is_compared_with_the_velocity_layer():
    from chuteflow.claims.paper import concentration
    y = np.linspace(-22, 22, 177)
    b = 22.0
    def c_of(layer):   # a dip next to each wall, `layer` d wide
        return 0.82 - 0.1 * np.clip(1 - (b - np.abs(y)) / layer, 0, 1)
    rng = np.random.default_rng(0)
    cw = np.array([c_of(8.0 + rng.normal(0, 0.5)) for _ in range(8)])
    d = xr.Dataset({"C": ("y", cw.mean(0)), "C_window": (("window", "y"), cw)},
                   coords={"y": y}, attrs={"half_width": b, "width": 44.0, "tilt_deg": 0.0,
                                           "variant": "free"})
    key = (44.0, 0.0, "free")
    rows = concentration({key: d}, {key: fit(44, beta_lo=8.0, beta_up=8.0)})
    layer, ratio = rows
    assert 6 < layer.ours < 9 and 0 < layer.uncertainty < 1
    assert "velocity layer" in ratio.claim and ratio.ours == pytest.approx(layer.ours / 8.0)
    assert ratio.uncertainty > 0


def test_a_fit_on_its_bound_says_so_in_the_claims():
    from chuteflow.claims.paper import _ngf_parameters, model_parameter
    par = xr.Dataset({"alpha": ((), 0.5), "alpha_se": ((), 0.02), "at_bound": ((), 1)})
    assert model_parameter(par, "alpha", "alpha").verdict.startswith("the fit sits on a bound")
    par["at_bound"] = ((), 0)
    assert "bound" not in model_parameter(par, "alpha", "alpha").verdict
    ng = xr.Dataset(attrs={"n_params_ngf": 3, "ngf_parameters": "fit", "ngf_at_bound": 1})
    assert "the fit sits on a bound" in _ngf_parameters(ng)
    ng.attrs.update(n_params_ngf=0, ngf_parameters="measured", ngf_at_bound=0)
    text = _ngf_parameters(ng)
    assert text.startswith("none fitted") and "measured on the material" in text
