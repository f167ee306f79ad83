"""chuteflow.profile.balance: the signed momentum balance is the (c^2 - y^2)-weighted along-flow
gradient of sigma_x plus the density's excess (momentum along the flow, issue 22)."""
import numpy as np
import pytest
import xarray as xr
from chuteflow.core.io import open_dataset
from chuteflow.profile import balance
from conftest import ROOT


def test_slope_weights_give_the_least_squares_slope():
    rng = np.random.default_rng(3)
    y = np.linspace(-6.0, 6.0, 12001)    # a discrete sum: O(dy/c) from the integral
    c = 4.0
    coef = rng.normal(size=6)
    f = np.polynomial.polynomial.polyval(y, coef)
    df = np.polynomial.polynomial.polyval(y, np.polynomial.polynomial.polyder(coef))
    core = np.abs(y) <= c
    slope = np.polyfit(y[core], f[core], 1)[0]
    assert slope == pytest.approx(float(balance.slope_weights(y, c) @ df), rel=1e-3)
    assert balance.cell_weights(np.arange(-5.0, 6.0, 2.0), c).sum() == pytest.approx(1.0)


def synthetic_profile(grad, rho, tilt_deg=0.0, n_windows=3):
    """A band whose sigma_x(h, y) = 50 + grad(y) h and whose tau(y) integrates the along-flow
    momentum balance: d tau/dy = cos(theta) rho(y) + grad(y)."""
    b = 8.0
    y = np.linspace(-b, b, 641)
    y_cell = np.arange(-b + 0.25, b, 0.5)
    h = np.arange(1.0, 61.0, 2.0)
    cos_t = np.cos(np.radians(tilt_deg))
    dtau = cos_t * rho(y) + grad(y)
    tau = np.concatenate([[0.0], np.cumsum(0.5 * (dtau[1:] + dtau[:-1]) * np.diff(y))])
    tau -= np.interp(0.0, y, tau)
    lo, hi = 20.0, 44.0
    sx = 50.0 + grad(y_cell)[None, :] * h[:, None]
    cut = {end: np.tile(50.0 + grad(y_cell) * at, (n_windows, 1)) for end, at in (("upper", hi),
                                                                                 ("lower", lo))}
    # the walls carry what the end cuts do not (the band's budget, its density averaging 1)
    walls = -1.0 - grad(y_cell).mean() / cos_t
    ds = xr.Dataset({
        "tau_window": (("window", "y"), np.tile(tau, (n_windows, 1))),
        "rho_window": (("window", "y"), np.tile(rho(y), (n_windows, 1))),
        "col_sigma_x_hy_window": (("window", "h", "y_cell"), np.tile(sx, (n_windows, 1, 1))),
        "cut_sigma_x_upper_y_window": (("window", "y_cell"), cut["upper"]),
        "cut_sigma_x_lower_y_window": (("window", "y_cell"), cut["lower"]),
        "budget_wall_window": (("window",), np.full(n_windows, walls)),
        "seed": (("window",), np.arange(n_windows) + 1)},
        coords={"y": y, "y_cell": y_cell, "h": h})
    ds.attrs.update(half_width=b, tilt_deg=tilt_deg, band_h_lo=lo, band_h_hi=hi)
    return ds


@pytest.mark.parametrize("tilt", [0.0, 45.0])
def test_balance_equals_its_terms_on_a_band_that_obeys_newton(tilt):
    # sigma_x falls along the flow over the core and rises over the outer parts (the
    # cross-section's redistribution), the core is denser than the band's mean
    grad = lambda y: -0.15 * np.cos(np.pi * y / 8.0)            # noqa: E731
    rho = lambda y: 1.0 + 0.02 * (1.0 / 3.0 - (y / 8.0) ** 2)  # noqa: E731  (mean 1)
    t = balance.window_terms(synthetic_profile(grad, rho, tilt), wall_exclusion=2.0)
    assert t["balance"] == pytest.approx(t["predicted"], abs=2e-3)
    assert t["gradient"][0] < -0.05 and t["density"][0] > 0.002
    assert t["gradient_core"][0] < 0 < t["gradient_outer"][0]
    # the budget sees the width's mean gradient only: here the cross-section redistributes
    # and the centre-weighted balance is more negative than the walls' deficit
    assert t["walls"][0] == pytest.approx(t["gradient_width"][0])
    assert t["balance"][0] < t["walls"][0]
    # a uniform band: no gradient, the band's own density -> the balance vanishes
    flat = balance.window_terms(synthetic_profile(lambda y: 0 * y, lambda y: 1 + 0 * y, tilt), 2.0)
    assert np.abs(flat["balance"]).max() < 1e-6
    assert np.abs(flat["predicted"]).max() < 1e-9


def test_a_profile_without_the_along_flow_fields_is_refused_by_name():
    ds = synthetic_profile(lambda y: 0 * y, lambda y: 1 + 0 * y).drop_vars(
        "cut_sigma_x_upper_y_window")
    with pytest.raises(KeyError, match="cut_sigma_x_upper_y_window"):
        balance.window_terms(ds, 2.0)


@pytest.mark.parametrize("width", [10, 16, 28, 44])
def test_the_campaign_balance_is_its_terms(width):
    """On the committed widths campaign (2 x 2b margins, 8-11 seeds), Newton along the flow:
    window by window the balance follows its terms (r 0.77-0.96 there), on the mean they agree
    within 3 paired se (|z| <= 1 there; without the density term, z -4 at 16 and 28), and
    the walls' deficit is the width's mean end-cut difference."""
    prof = open_dataset(ROOT / "studies" / "margins" / "profiles" / f"w{width}_t0_lid_free.nc")
    t = balance.window_terms(prof, float(prof.attrs["wall_exclusion"]))
    assert np.corrcoef(t["balance"], t["predicted"])[0, 1] > 0.7
    m, se, how = balance.seed_mean_se(t["balance"] - t["predicted"], prof["seed"].values)
    assert how == "seeds" and abs(m) < 3 * se
    assert abs(float(np.mean(t["walls"] - t["gradient_width"]))) < 0.01
