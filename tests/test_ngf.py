"""The nonlocal granular fluidity model: flow rate, symmetry, convergence, extremes, fit."""
import numpy as np
import pytest
from chuteflow.theory import ngf
from chuteflow.theory.model import ModelError
from scipy import integrate

PAR = dict(A=0.8, mu_s=0.40, c=1.5)


def u_on(b, tilt, n=2001, **kw):
    y = np.linspace(-b, b, n)
    return y, ngf.velocity_profile(y, b, tilt, n=n, **{**PAR, **kw})


@pytest.mark.parametrize("b,tilt", [(8, 0), (8, 45), (5, 59.2), (100, 0), (8, 71.9)])
def test_flow_rate_condition(b, tilt):
    y, u = u_on(b, tilt)
    assert np.all(np.isfinite(u))
    assert integrate.trapezoid(u, y) / (2 * b) == pytest.approx(1.0, abs=1e-9)


def test_symmetric_at_theta_zero():
    _, u = u_on(8, 0)
    np.testing.assert_allclose(u, u[::-1], atol=1e-12)


def test_grid_convergence():
    y = np.linspace(-8, 8, 17)
    coarse = ngf.velocity_profile(y, 8, 30, n=401, **PAR)
    fine = ngf.velocity_profile(y, 8, 30, n=12801, **PAR)
    finer = ngf.velocity_profile(y, 8, 30, n=25601, **PAR)
    assert np.max(np.abs(coarse - fine)) < 1e-3
    assert np.max(np.abs(fine - finer)) < np.max(np.abs(coarse - fine)) / 10


def test_very_wide_channel_is_stable_and_its_wall_layer_saturates():
    y, u = u_on(100, 0, n=8001)
    assert np.all(np.isfinite(u))
    assert np.ptp(u[np.abs(y) < 50]) < 1e-6     # a flat plug far from the walls
    # wall layer (plug minus u one grain from the wall) stops changing with width
    y1, u1 = u_on(200, 0, n=16001)
    y2, u2 = u_on(400, 0, n=32001)
    d200 = u1.max() - np.interp(199.0, y1, u1)
    d400 = u2.max() - np.interp(399.0, y2, u2)
    assert d400 == pytest.approx(d200, rel=0.05)


def test_regularisation_does_not_change_results():
    y = np.linspace(-8, 8, 33)
    kw = {**PAR, "mu_s": 0.3249196962329063}   # mu_s = mu_wall: xi diverges at the walls
    a = ngf.velocity_profile(y, 8, 0, eps=1e-8, **kw)
    b = ngf.velocity_profile(y, 8, 0, eps=1e-5, **kw)
    assert np.all(np.isfinite(a)) and np.max(np.abs(a - b)) < 1e-4


def test_beyond_flow_limit_is_refused():
    with pytest.raises(ModelError):
        ngf.velocity_profile([0.0], 8, 80, **PAR)


def test_fit_recovers_a_known_profile():
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    grid = np.linspace(-b, b, 801)
    t, P = ngf.closed_form_mu_p(grid, b, 0, 18.0)
    S = ngf.shape_profile(grid, t, P, 0.8, 0.40)
    u = 1.0 + 1.5 * ngf._binned(y, 1.0, b, S, grid)
    r = ngf.fit([{"y": y, "u": u, "u_se": np.full_like(u, 0.01), "half_width": b,
                  "tilt_deg": 0.0}])
    assert r["c"] == pytest.approx(1.5, rel=1e-2)
    assert r["A"] == pytest.approx(0.8, rel=2e-2)
    assert r["mu_s"] == pytest.approx(0.40, rel=2e-2)


def test_two_sided_equals_one_sided_below_yield():
    b = 8.0
    grid = np.linspace(-b, b, 801)
    t, P = ngf.closed_form_mu_p(grid, b, 0, 18.0)
    one = ngf.shape_profile(grid, t, P, 0.8, 0.40)
    two = ngf.shape_profile(grid, t, P, 0.8, 0.40, two_sided=True)
    np.testing.assert_allclose(one, two, atol=1e-12)


def test_fit_finds_a_mu_s_below_the_walls_stress_ratio():
    # the wall's stress ratio tan 18 deg = 0.325 > mu_s: the old fit could not reach it
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    grid = np.linspace(-b, b, 801)
    t, P = ngf.closed_form_mu_p(grid, b, 0, 18.0)
    S = ngf.shape_profile(grid, t, P, 0.6, 0.27, two_sided=True)
    u = 1.0 + 1.2 * ngf._binned(y, 1.0, b, S, grid)
    r = ngf.fit([{"y": y, "u": u, "u_se": np.full_like(u, 0.005), "half_width": b,
                  "tilt_deg": 0.0}])
    assert r["mu_s"] == pytest.approx(0.27, abs=0.01) and r["mu_s"] < r["mu_max"]
    assert r["A"] == pytest.approx(0.6, rel=0.05) and not r["at_bound"]


def test_wall_slip_sets_the_amplitude():
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    grid = np.linspace(-b, b, 801)
    t, P = ngf.closed_form_mu_p(grid, b, 0, 18.0)
    S = ngf._binned(y, 1.0, b, ngf.shape_profile(grid, t, P, 0.6, 0.27, two_sided=True), grid)
    u = 1.0 + 1.7 * S
    assert ngf.wall_slip_amplitude({"u": u}, S) == pytest.approx(1.7, rel=1e-12)


def test_periodic_fluidity_limits():
    n = 200
    y = np.arange(n) * 0.2
    P = np.full(n, 20.0)
    mu = 0.4 * np.cos(2 * np.pi * y / (n * 0.2))
    law = dict(mu_s=0.27, mu_2=0.86, i_0=0.45)
    g_loc = ngf.local_fluidity(mu, P, **law)
    # a tiny cooperativity length: the local law; a long one spreads flow into the plugs
    local = ngf.periodic_fluidity(y, mu, P, 1e-3, **law)
    np.testing.assert_allclose(local, g_loc, atol=1e-3 * g_loc.max())
    wide = ngf.periodic_fluidity(y, mu, P, 1.0, **law)
    plug = np.abs(mu) < 0.1
    assert np.all(g_loc[plug] == 0) and np.all(wide[plug] > 0)
    assert np.all(wide >= -1e-12)
    # below yield everywhere: no flow at all
    assert np.allclose(ngf.periodic_fluidity(y, 0.5 * mu, P, 1.0, **law), 0.0)
