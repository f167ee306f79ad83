"""Coarse-graining checked on synthetic particle data whose fields are known exactly."""
import math

import numpy as np
import pytest
import xarray as xr
from chuteflow.core import io, kernels
from chuteflow.core.io import var
from chuteflow.profile import coarse as profile
from scipy import integrate

P = dict(kernel="gaussian", kernel_width=0.5, bin_width=1.0, grid_spacing=0.1, box_width=1.5,
         fluct_cells=[2.0], allow_unsteady=False, flux_tol=0.02, wall_exclusion=1.0)


def synthetic_run(y, dx, b=5.0, contacts=None, n_samples=4, L=10.0, vx=None, radius=0.5):
    """A minimal run dataset: the same grains at every sample, all inside the band."""
    n = len(y)
    rs = np.repeat(np.arange(n_samples), n)
    grain = np.tile(np.arange(n), n_samples)
    plate = np.full(n_samples, 0.0)
    xg = np.tile(-np.linspace(1, L - 1, n), n_samples) if n else np.zeros(0)
    c = contacts or {}
    nc = len(c.get("fx", []))
    cs = np.repeat(np.arange(n_samples), nc)
    rep = lambda k, d=0.0: np.tile(np.asarray(c.get(k, []), float), n_samples)  # noqa: E731
    ds = xr.Dataset({
        "radius": var(np.full(n, radius), ("grain",), "d", "r"),
        "mass": var(np.full(n, math.pi * radius ** 2), ("grain",), "1", "m"),
        "sample_travel": var(np.arange(1, n_samples + 1) * 0.25, ("sample",), "d", "t"),
        "plate_x": var(plate, ("sample",), "d", "p"),
        "record_sample": var(rs, ("record",), "1", "s"),
        "record_grain": var(grain, ("record",), "1", "g"),
        "x": var(xg, ("record",), "d", "x"), "y": var(np.tile(y, n_samples), ("record",), "d", "y"),
        "dx": var(np.tile(dx, n_samples), ("record",), "d", "dx"),
        "dy": var(np.zeros(n * n_samples), ("record",), "d", "dy"),
        "vx": var(np.tile(dx / 0.25 if vx is None else vx, n_samples), ("record",), "1", "vx"),
        "vy": var(np.zeros(n * n_samples), ("record",), "1", "vy"),
        "contact_sample": var(cs, ("contact",), "1", "s"),
        "contact_a": var(np.tile(np.asarray(c.get("a", []), int), n_samples), ("contact",), "1", "a"),
        "contact_b": var(np.tile(np.asarray(c.get("partner", []), int), n_samples), ("contact",), "1", "b"),
        "fx": var(rep("fx"), ("contact",), "1", "f"), "fy": var(rep("fy"), ("contact",), "1", "f"),
        "ax": var(rep("ax"), ("contact",), "d", "a"), "ay": var(rep("ay"), ("contact",), "d", "a"),
        "lx": var(rep("lx"), ("contact",), "d", "l"), "ly": var(rep("ly"), ("contact",), "d", "l"),
        "window_start": var(np.array([0.0]), ("window",), "d", "w"),
        "window_end": var(np.array([n_samples * 0.25]), ("window",), "d", "w"),
        "window_steady": var(np.array([1]), ("window",), "1", "w"),
    }, attrs={"title": "chuteflow DEM run synthetic", "steady": 1, "half_width": b,
              "tilt_deg": 0.0, "band_h_lo": 0.0, "band_h_hi": L,
              "sample_interval_travel": 0.25})
    return ds


@pytest.mark.parametrize("kind", ["gaussian", "lucy"])
def test_kernel_integrates_to_one_and_cdf_matches(kind):
    s = np.linspace(-5, 5, 20001)
    assert integrate.simpson(kernels.kernel_pdf(s, kind, 0.7), x=s) == pytest.approx(1, abs=1e-8)
    cdf = kernels.kernel_cdf(s, kind, 0.7)
    num = integrate.cumulative_simpson(kernels.kernel_pdf(s, kind, 0.7), x=s, initial=0)
    assert np.max(np.abs(cdf - num)) < 1e-6


def test_uniform_translation():
    y = np.linspace(-4.4, 4.4, 45)
    d = profile.coarse_grain_run(synthetic_run(y, np.full(45, 0.25 * 1.2)), P)
    np.testing.assert_allclose(d["u_window"].values[0], 1.2, rtol=1e-6)
    core = np.abs(d["y"].values) < 3
    np.testing.assert_allclose(d["ucg_window"].values[0][core], 1.2, rtol=1e-6)


def test_simple_shear_binned_profile_is_exact():
    y = np.repeat(np.arange(-4.5, 5.0, 1.0), 5) + np.tile(np.linspace(-0.4, 0.4, 5), 10)
    gamma = 0.1
    d = profile.coarse_grain_run(synthetic_run(y, 0.25 * (1 + gamma * y)), P)
    np.testing.assert_allclose(d["u_window"].values[0], 1 + gamma * d["y_bin"].values, atol=1e-9)


def test_single_contact_stress_integrates_to_f_times_l():
    y = np.array([0.0, 1.0])
    f = np.array([0.3, 2.0])
    branch = np.array([0.2, -1.0])   # centre a minus centre b
    c = {"a": [0], "partner": [1], "fx": [f[0]], "fy": [f[1]], "ax": [-5.0], "ay": [0.0],
         "lx": [branch[0]], "ly": [branch[1]]}
    L = 10.0
    d = profile.coarse_grain_run(synthetic_run(y, np.zeros(2), contacts=c, L=L), P)
    yg = d["y"].values
    rho_bulk = d.attrs["rho_bulk_sim"]
    syy = d["sigma_y_window"].values[0] * rho_bulk
    sxy = d["tau_window"].values[0] * rho_bulk
    # Integral across the section of the band-averaged stress = f_b l_b / L.
    assert integrate.simpson(syy, x=yg) == pytest.approx(f[1] * branch[1] / L, rel=1e-3)
    assert integrate.simpson(sxy, x=yg) == pytest.approx(0.5 * (f[0] * branch[1] + f[1] * branch[0]) / L,
                                                         rel=1e-3)
    # and the stress lives on the branch segment between the two centres
    assert np.all(np.abs(syy[(yg < -2.5) | (yg > 3.5)]) < 1e-4 * np.abs(syy).max())


def test_disk_strip_area():
    r = np.array([0.5])
    assert kernels.disk_strip_area(np.array([0.0]), r, -1, 1)[0] == pytest.approx(math.pi / 4)
    assert kernels.disk_strip_area(np.array([0.0]), r, 0, 1)[0] == pytest.approx(math.pi / 8)


def test_unsteady_run_is_refused():
    run = synthetic_run(np.zeros(3), np.zeros(3))
    run.attrs["steady"] = 0
    with pytest.raises(profile.ProfileError, match="steady"):
        profile.coarse_grain_run(run, P)


def test_netcdf_round_trip_keeps_values_and_attributes(tmp_path):
    y = np.linspace(-4.4, 4.4, 45)
    d = profile.coarse_grain_run(synthetic_run(y, np.full(45, 0.25)), P)
    c = profile.combine([d], [1], [{"variant": "free", "column": "lid",
                                    "inertial_number": 1e-3}], P)
    c.attrs.update(io.provenance("profile", {"profile": P}, 0.1))
    path = tmp_path / "p.nc"
    io.write_dataset(c, path)
    back = io.open_dataset(path, stage="profile")
    for v in ("u", "sigma_y", "tau", "C"):
        np.testing.assert_array_equal(back[v].values, c[v].values)
        assert io.unit_of(back[v]) == c[v].attrs["units"]   # the scale survives as CF attrs
    assert back["tau"].attrs["units"] == "1" and back["tau"].attrs["unit_scale"] == "rho g d"
    assert io.params_of(back) == {"profile": P}
    assert not list(tmp_path.glob(".*tmp*"))


def test_bad_result_files_name_the_file(tmp_path):
    missing = tmp_path / "nope.nc"
    with pytest.raises(io.ResultFileError, match="nope.nc: file does not exist"):
        io.open_dataset(missing)
    trunc = tmp_path / "trunc.nc"
    trunc.write_bytes(b"CDF\x01\x00\x00")
    with pytest.raises(io.ResultFileError, match="trunc.nc: not a readable netCDF"):
        io.open_dataset(trunc)
    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(foreign, engine="netcdf4")
    with pytest.raises(io.ResultFileError, match="expected a chuteflow 'simulate' result"):
        io.open_dataset(foreign, stage="simulate")


def test_stress_profile_is_insensitive_to_kernel_width_on_a_plateau(tmp_path, smoke_config):
    """On a real (small) DEM run the core stresses change little between kernel widths."""
    from chuteflow import simulate
    from chuteflow.core.scene import Scene
    from chuteflow.simulate import pack as packmod

    cfg = smoke_config
    pk = packmod.make_packing(Scene(10, 0, 1), cfg["pack"], cfg["physics"])
    run = simulate.run_scene(Scene(10, 0, 1), pk, cfg["physics"], cfg["simulate"])
    out = {}
    for w in (0.35, 0.5, 0.7):
        d = profile.coarse_grain_run(run, {**P, "kernel_width": w, "grid_spacing": 0.25})
        core = np.abs(d["y"].values) <= 3
        out[w] = (d["sigma_y_window"].values.mean(0)[core].mean(),
                  d["tau_window"].values.mean(0)[core])
    sy = np.array([v[0] for v in out.values()])
    assert np.ptp(sy) / sy.mean() < 0.02
    tau_ref = out[0.5][1]
    for w in (0.35, 0.7):
        assert np.max(np.abs(out[w][1] - tau_ref)) < 0.1 * np.max(np.abs(tau_ref)) + 0.2


def test_unsteady_profile_is_flagged_and_model_refuses_to_calibrate_on_it(tmp_path):
    from chuteflow.stages import model as model_stage
    from chuteflow.theory import model

    y = np.linspace(-4.4, 4.4, 45)
    d = profile.coarse_grain_run(synthetic_run(y, np.full(45, 0.25 * 0.8)), P)  # flux 0.8
    c = profile.combine([d], [1], [{"variant": "free", "column": "lid",
                                    "inertial_number": 1e-3}], P)
    assert int(c["flux_check"]) == 0 and c.attrs["steady"] == 0
    c.attrs.update(io.provenance("profile", {"profile": P}, 0.1))
    path = tmp_path / "cal.nc"
    io.write_dataset(c, path)
    with pytest.raises(model.ModelError, match="cal.nc: the calibration profile is flagged unsteady"):
        model_stage.run_fit(str(path), [], {"model": {"phi_source": "config", "phi_deg": 18.0,
                                                "global_fit": False}}, str(tmp_path / "p.nc"))
    assert not (tmp_path / "p.nc").exists()


def test_hydrostatic_column_across_the_channel():
    """Grains settled onto the lower wall by gravity along -y: sigma_y grows linearly with
    depth, d sigma_y/dy = -rho g (a real DEM state through the coarse-graining)."""
    from chuteflow.engines import pymunk as dm
    from chuteflow.simulate import pack as pk

    b, n = 8.0, 150
    r, x0, y0 = pk.random_deposition(2 * b, n, [0.8, 1.2], 0.5, 0.4,
                                     np.random.default_rng(5))
    num = dm.Numerics(dt=0.01, iterations=30, collision_slop=0.002, collision_bias=0.001)
    ph = dm.Physics(friction=0.36, wall_friction=0.36, plate_friction=0.36)
    # gravity across the channel onto the rods at y = -b; plate at x = 0
    c = dm.Chute(b, r, x0, y0, (0.0, -1.0), ph, num, wall_x_range=(x0.min() - 5, 5),
                 plate_x=0.0, damping=0.3)
    c.step(6000)
    st, ct = c.state(), c.contacts()
    assert dm.check_state(st, ct, c, "hydrostatic", 0.1, 1.0)["ke_mean"] < 1e-6
    a, bb = ct["a"], ct["partner"]
    lx = np.where(bb >= 0, st["x"][a] - st["x"][np.maximum(bb, 0)], st["x"][a] - ct["cx"])
    ly = np.where(bb >= 0, st["y"][a] - st["y"][np.maximum(bb, 0)], st["y"][a] - ct["cy"])
    xmin = float(st["x"].min())
    band = {"a": a, "partner": bb, "fx": ct["fx"], "fy": ct["fy"], "ax": st["x"][a], "ay": st["y"][a],
            "lx": lx, "ly": ly}
    run = synthetic_run(np.zeros(0), np.zeros(0), b=b, contacts=band, n_samples=1,
                        L=-xmin)
    # the grains themselves, for the density
    run = run.drop_vars([v for v in run.data_vars if run[v].dims == ("record",)] +
                        ["radius", "mass"])
    recs = synthetic_run(st["y"], np.zeros(n), b=b, n_samples=1, L=-xmin)
    for v in ("record_sample", "record_grain", "y", "dx", "dy", "vx", "vy"):
        run[v] = recs[v]
    run["radius"] = (("grain",), r, {"units": "d", "long_name": "r"})
    run["mass"] = (("grain",), np.pi * r ** 2, {"units": "1", "long_name": "m"})
    run["x"] = (("record",), st["x"], {"units": "d", "long_name": "x"})
    run.attrs["band_h_hi"] = -xmin + 1.0
    d = profile.coarse_grain_run(run, {**P, "kernel_width": 0.7})
    yg = d["y"].values
    # In simulation units (the section is only partly filled here, so compare with the
    # local density rather than the section's mean): d sigma_y/dy = -rho(y) g.
    unit = d.attrs["rho_bulk_sim"]
    sy = d["sigma_y_window"].values[0] * unit
    rho = d["rho_window"].values[0] * unit
    top = float(st["y"].max())
    core = (yg > -b + 2.0) & (yg < top - 2.5)
    slope = np.polyfit(yg[core], sy[core], 1)[0]
    assert slope == pytest.approx(-rho[core].mean(), rel=0.05)


def test_fluctuations_split_into_column_wide_and_local_parts():
    """Synthetic cells: a band-wide stress that changes between snapshots plus independent
    cell noise. The split recovers each part, and their variances add up to the total;
    the yield fraction counts the cells with |tau| >= mu sigma_y."""
    rng = np.random.default_rng(2)
    b, L, ell, ns = 4.0, 12.0, 2.0, 200
    ncx, ncy = int(L / ell), int(2 * b / ell)
    band = {"half_width": b, "L": L, "yg": -b + ell * (np.arange(ncy) + 0.5), "h_lo": 0.0}
    column = rng.normal(0, 3.0, ns)               # whole band, per snapshot
    cx, cy, s_id, tau = [], [], [], []
    for s in range(ns):
        for ix in range(ncx):
            for iy in range(ncy):
                cx.append((ix + 0.5) * ell)
                cy.append(-b + (iy + 0.5) * ell)
                s_id.append(s)
                tau.append(column[s] + rng.normal(0, 1.0))
    cx, cy, tau = np.array(cx), np.array(cy), np.array(tau) * ell * ell
    # one contact per cell, branch (0, 1): tau_c = 0.5 fx ly / ell^2, sigma_y = fy ly / ell^2
    c = {"fx": 2 * tau, "fy": np.full(len(tau), 10.0 * ell * ell), "lx": np.zeros(len(tau)),
         "ly": np.ones(len(tau)), "ax": L - cx, "ay": cy + 0.5, "px": np.full(len(tau), L),
         "sample": np.array(s_id)}
    out = profile.stress_fluctuations(c, band, np.arange(ns), [ell], mu_yield=0.3)
    col, loc, tot = out["fl_col_std"][0], out["fl_loc_std"][0], out["fl_std"][0]
    assert np.allclose(col, 3.0, rtol=0.15)
    assert np.allclose(loc, 1.0, rtol=0.1)
    assert np.allclose(tot ** 2, col ** 2 + loc ** 2, rtol=1e-6)
    expected = np.mean(np.abs(tau / (ell * ell)) >= 3.0)  # mu sigma_y = 0.3 x 10
    assert np.allclose(out["yield_fraction"][0], expected, atol=0.03)
