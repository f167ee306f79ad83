"""The DEM engine: contact conventions, friction, force balance, gravity, lid, guards."""
import copy
import math

import numpy as np
import pymunk
import pytest
from chuteflow import simulate
from chuteflow.core.scene import Scene
from chuteflow.engines import pymunk as dem
from chuteflow.simulate import pack

MU = math.tan(math.radians(19.5))
NUM = dem.Numerics(dt=0.01, iterations=20, collision_slop=0.005, collision_bias=0.001)


def physics(mu=MU, mu_wall=MU, mu_plate=MU):
    return dem.Physics(friction=mu, wall_friction=mu_wall, plate_friction=mu_plate)


@pytest.fixture(scope="module")
def small_packing(smoke_config):
    return pack.make_packing(Scene(8, 0, 1), smoke_config["pack"], smoke_config["physics"])


def settled(packing, gravity=(1.0, 0.0), steps=1500, **kw):
    c = dem.Chute(4.0, packing["radius"].values, packing["x"].values, packing["y"].values,
                  gravity, physics(), NUM, wall_x_range=(-40, 5), plate_x=0.0, **kw)
    c.step(steps)
    return c


def test_force_on_resting_grain_is_minus_its_weight():
    c = dem.Chute(3.0, np.array([0.5]), np.array([-0.5]), np.array([0.0]), (1.0, 0.0),
                  physics(), NUM, wall_x_range=(-5, 2), plate_x=0.0)
    c.step(300)
    ct = c.contacts()
    assert list(ct["partner"]) == [dem.PLATE]
    assert ct["fx"][0] == pytest.approx(-c.mass[0], rel=1e-6)
    assert abs(ct["fy"][0]) < 1e-9


def test_pair_force_sign_and_branch_convention():
    # Two stacked grains on the plate: the lower one pushes the upper one up (-x).
    c = dem.Chute(3.0, np.array([0.5, 0.5]), np.array([-0.5, -1.5]), np.array([0.0, 0.0]),
                  (1.0, 0.0), physics(), NUM, wall_x_range=(-5, 2), plate_x=0.0)
    c.step(500)
    ct = c.contacts()
    pair = np.nonzero(ct["partner"] >= 0)[0]
    assert len(pair) == 1
    i = pair[0]
    upper = 1 if ct["a"][i] == 1 else 0
    f_on_upper = ct["fx"][i] if ct["a"][i] == upper else -ct["fx"][i]
    assert f_on_upper == pytest.approx(-c.mass[1], rel=1e-4)


@pytest.mark.parametrize("mu_plate_deg", [19.5, 30.0])
def test_rotation_blocked_disk_starts_to_slide_at_atan_mu(mu_plate_deg):
    mu_p = math.tan(math.radians(mu_plate_deg))

    def slide(theta_deg):
        th = math.radians(theta_deg)
        c = dem.Chute(3.0, np.array([0.5]), np.array([-0.5]), np.array([0.0]),
                      (math.cos(th), math.sin(th)), physics(mu_plate=mu_p), NUM,
                      wall_x_range=(-5, 2), plate_x=0.0, rotation_blocked=True)
        y0 = c.state()["y"][0]
        c.step(300)
        return abs(c.state()["y"][0] - y0)

    assert slide(mu_plate_deg - 1.0) < 1e-3
    assert slide(mu_plate_deg + 1.0) > 0.05


def test_contact_friction_equals_configured_value_for_every_pair_type():
    mu, mu_w, mu_p = 0.3, 0.5, 0.2
    # grain 0 on the plate, grain 1 on grain 0, grain 2 against the wall rods.
    c = dem.Chute(2.0, np.array([0.5, 0.5, 0.5]), np.array([-0.5, -1.45, -1.0]),
                  np.array([0.0, 0.0, 1.55]), (1.0, 0.3), physics(mu, mu_w, mu_p), NUM,
                  wall_x_range=(-5, 2), plate_x=0.0)
    c.step(5)
    seen = {}

    def record(arb):
        kinds = []
        for sh in arb.shapes:
            body = sh.body
            if body is c.plate:
                kinds.append("plate")
            elif body.body_type == pymunk.Body.STATIC:
                kinds.append("wall")
            else:
                kinds.append("grain")
        seen[tuple(sorted(kinds))] = arb.friction

    for body in c.bodies:
        body.each_arbiter(record)
    assert seen[("grain", "grain")] == pytest.approx(mu)
    assert seen[("grain", "wall")] == pytest.approx(mu_w)
    assert seen[("grain", "plate")] == pytest.approx(mu_p)


def test_settled_column_force_balance(small_packing):
    c = settled(small_packing)
    ct = c.contacts()
    boundary = ct["partner"] < 0
    weight = c.mass.sum()
    assert -ct["fx"][boundary].sum() == pytest.approx(weight, rel=0.01)
    # Lateral forces of the two walls cancel.
    assert abs(ct["fy"][boundary].sum()) < 0.01 * weight


def test_tilted_bin_lower_wall_carries_the_load(small_packing):
    th = math.radians(45)
    c = settled(small_packing, gravity=(math.cos(th), -math.sin(th)))
    st, ct = c.state(), c.contacts()
    wall = ct["partner"] == dem.WALL
    lower = wall & (st["y"][ct["a"]] < 0)
    upper = wall & (st["y"][ct["a"]] > 0)
    f_lower, f_upper = ct["fy"][lower].sum(), ct["fy"][upper].sum()
    assert f_lower > 0  # the lower wall pushes the grains up (+y)
    assert f_lower > 3 * abs(f_upper)
    # walls and plate (by friction) together carry the across-channel weight m g sin(theta)
    boundary = ct["partner"] < 0
    assert ct["fy"][boundary].sum() == pytest.approx(c.mass.sum() * math.sin(th), rel=0.01)
    assert -ct["fx"][boundary].sum() == pytest.approx(c.mass.sum() * math.cos(th), rel=0.01)


def _sim_params(cfg, **over):
    p = copy.deepcopy(cfg["simulate"])
    p.update(over)
    return p


def test_lid_presses_with_the_configured_force(small_packing, cfg):
    top = float((small_packing["x"] - small_packing["radius"]).min())
    f_lid = simulate.lid_force(4.0, 0.8, 0.35)
    c = dem.Chute(4.0, small_packing["radius"].values, small_packing["x"].values,
                  small_packing["y"].values, (1.0, 0.0), physics(), NUM,
                  wall_x_range=(top - 5, 5), plate_x=0.0, lid_x=top, lid_force=f_lid)
    c.step(1000)
    forces = []
    for _ in range(20):
        c.step(20)
        ct = c.contacts()
        forces.append(ct["fx"][ct["partner"] == dem.LID].sum())
    assert np.mean(forces) == pytest.approx(f_lid, rel=0.05)


@pytest.fixture(scope="module")
def smoke_w8_run(small_packing, smoke_config):
    """The smoke scene's run (default smoke settings, lid servo on), made once."""
    return simulate.run_scene(Scene(8, 0, 1), small_packing, smoke_config["physics"],
                              smoke_config["simulate"])


def test_smoke_scene_reaches_steady_flux_and_is_deterministic(small_packing, cfg, smoke_w8_run):
    a = smoke_w8_run
    b = simulate.run_scene(Scene(8, 0, 1), small_packing, cfg["physics"], cfg["simulate"])
    assert a.attrs["steady"] == 1
    steady = a["window_steady"].values == 1
    assert abs(a["window_flux"].values[steady].mean() - 1) < cfg["simulate"]["steady_flux_tol"]
    assert np.isfinite(a.attrs["inertial_number"]) and a.attrs["inertial_number"] > 0
    for v in ("x", "y", "dx", "fx", "fy", "window_flux"):
        np.testing.assert_array_equal(a[v].values, b[v].values)


def test_rotation_blocked_variant_has_no_spin(small_packing, cfg):
    ds = simulate.run_scene(Scene(8, 0, 1, "blocked"), small_packing, cfg["physics"],
                            cfg["simulate"])
    assert np.all(ds["omega"].values == 0)


def test_guard_overlap_with_a_far_too_large_time_step(small_packing, cfg):
    p = _sim_params(cfg, numerics={**cfg["simulate"]["numerics"], "dt": 0.1, "iterations": 1},
                    overlap_max=0.02)
    with pytest.raises(dem.DEMError, match=r"w8_t0_lid_free_s1.*(overlap_spike_factor x "
                       r"overlap_max = 0.04|consecutive|blow-up)"):
        simulate.run_scene(Scene(8, 0, 1), small_packing, cfg["physics"], p)


def test_guard_no_flow_names_scene(small_packing, cfg):
    # Nearly horizontal bin with very rough walls and no lid load: the grains rest on
    # the lower wall and do not follow the plate.
    ph = {**cfg["physics"], "wall_friction_angle_deg": 80.0}
    # Grain order pinned: in this pathological bin a grain may instead creep round the
    # end of the wall rods (the escape guard, tested below) depending on the solver order
    # (and on Chipmunk's contact persistence).
    p = _sim_params(cfg, janssen_k_mu=10.0,
                    numerics={**cfg["simulate"]["numerics"], "spatial_order": False,
                              "collision_persistence": 3})
    with pytest.raises(dem.DEMError, match=r"w8_t85_lid_free_s1.*no flow"):
        simulate.run_scene(Scene(8, 85, 1), small_packing, ph, p)


def test_guard_nan_and_escape():
    c = dem.Chute(3.0, np.array([0.5]), np.array([-0.5]), np.array([0.0]), (1.0, 0.0),
                  physics(), NUM, wall_x_range=(-5, 2), plate_x=0.0)
    st, ct = c.state(), c.contacts()
    bad = dict(st, x=np.array([np.nan]))
    with pytest.raises(dem.DEMError, match="non-finite"):
        dem.check_state(bad, ct, c, "scene X", 0.1, 1.0)
    out = dict(st, y=np.array([5.0]))
    with pytest.raises(dem.DEMError, match="left the channel"):
        dem.check_state(out, ct, c, "scene X", 0.1, 1.0)
    hot = dict(st, vx=np.array([100.0]))
    with pytest.raises(dem.DEMError, match="kinetic energy"):
        dem.check_state(hot, ct, c, "scene X", 0.1, 1.0)


def test_packing_is_random_bidisperse_and_at_rest(small_packing, smoke_config):
    r = small_packing["radius"].values
    assert set(np.round(np.unique(r), 6)) == {0.4, 0.6}
    assert abs(np.mean(r == 0.4) - 0.5) < 0.02
    assert small_packing.attrs["final_ke_per_grain"] < smoke_config["pack"]["ke_tol"]
    assert 0.7 < small_packing.attrs["area_fraction"] < 0.9
    # not a lattice: the rows of grain heights are not regularly spaced
    assert np.std(np.diff(np.sort(small_packing["x"].values))) > 0.05


def test_full_column_mode_runs_with_a_free_surface(cfg):
    p = copy.deepcopy(cfg["pack"])
    p["full_height"] = 24.0
    sc = Scene(8, 0, 1, "free", "full")
    pk = pack.make_packing(sc, p, cfg["physics"])
    assert pk.attrs["column"] == "full" and pk.attrs["column_height"] > 20
    ds = simulate.run_scene(sc, pk, cfg["physics"], cfg["simulate"])
    assert np.all(np.isnan(ds["lid_x"].values))   # no lid: a free surface
    # the band at the lid scene's distance from the plate, the free surface far above it
    assert ds.attrs["band_h_lo"] == pytest.approx(pk.attrs["measure_margin"])
    assert pk.attrs["column_height"] - ds.attrs["band_h_hi"] > 2 * pk.attrs["measure_margin"]
    assert ds.attrs["steady"] == 1


def test_a_full_column_is_sized_in_janssen_lengths_above_the_band(cfg):
    p = {**cfg["pack"], "full_janssen_lengths": 4, "full_k_mu": 0.28}
    h = pack.column_height(Scene(28, 0, 1, "free", "full"), p)
    margin = pack.measurement_margin(28, p)
    assert h == pytest.approx(margin + p["measure_height"] + 4 * 14 / 0.28)
    assert pack.column_height(Scene(28, 0, 1, "free", "full"),
                              {**p, "full_janssen_lengths": None}) == p["full_height"]


def test_lid_servo_converges_to_a_janssen_fixed_point():
    """Plate reaction of a Janssen column: F_sat + (F_lid - F_sat) q; the servo must reach
    F_sat from either side, never move more than max_change per window, and stop at gain 0."""
    f_sat, q = 300.0, 0.2
    for f0 in (150.0, 500.0):
        s = simulate.LidServo(f0, gain=1.0, balance_tol=0.02, max_change=0.5)
        steps = []
        for _ in range(8):
            before = s.force
            s.update(f_sat + (s.force - f_sat) * q)
            steps.append(abs(s.force - before) / before)
        assert s.force == pytest.approx(f_sat, rel=1e-4)
        assert max(steps) <= 0.5 + 1e-12
        assert s.balanced(f_sat + (s.force - f_sat) * q)
    assert simulate.LidServo.from_params({"gain": 0.0, "balance_tol": 0.05}, 100.0) is None
    assert simulate.LidServo.from_params(None, 100.0) is None


def test_lid_servo_balances_plate_and_lid_in_a_run(smoke_w8_run, cfg):
    """Under the servo the measured windows see a constant lid load that the plate's
    reaction matches (the walls carry the weight), and the load actually moved."""
    sim = cfg["simulate"]
    assert sim["lid_servo"]["gain"] > 0   # the smoke settings run the servo
    run = smoke_w8_run
    meas = run["window_steady"].values == 1
    lid = run["window_lid_force"].values
    ratio = run["window_plate_load"].values / lid
    assert run.attrs["steady"] == 1
    assert np.ptp(lid[meas]) == 0.0
    assert run.attrs["lid_force"] != run.attrs["lid_force_initial"]
    # 112 grains: single 3-d windows scatter by 10%, and over 12 measured windows the
    # plate/lid ratio is 0.86-0.89 (either contact persistence): the servo's balance holds
    # at onset, not to better than 0.2 in this tiny scene
    assert abs(ratio[meas].mean() - 1.0) < 0.2
    assert run.attrs["lid_k_mu_eff"] == pytest.approx(
        sim["janssen_k_mu"] * run.attrs["lid_force_initial"] / run.attrs["lid_force"])


def test_gravity_scale_scales_the_lid_and_the_contact_forces(small_packing, cfg):
    sim = copy.deepcopy(cfg["simulate"])
    sim.update(gravity_scale=2.0, measure_windows=1)
    run = simulate.run_scene(Scene(8, 0, 1), small_packing, cfg["physics"], sim)
    base = simulate.lid_force(4.0, float(small_packing.attrs["area_fraction"]),
                              sim["janssen_k_mu"])
    assert run.attrs["lid_force_initial"] == pytest.approx(2.0 * base)
    assert run.attrs["gravity_scale"] == 2.0
    # the plate carries weight + lid minus wall friction: of the order of the lid load
    assert 1.0 < run["window_plate_load"].values[-1] / base < 4.0


# --- speed settings (studies/speed/): they may change the solver's order, never the physics

FAST = dem.Numerics(dt=0.01, iterations=20, collision_slop=0.005, collision_bias=0.001,
                    spatial_order=True, spatial_hash_above=0)


def _chute(packing, numerics):
    return dem.Chute(4.0, packing["radius"].values, packing["x"].values, packing["y"].values,
                     (1.0, 0.0), physics(), numerics, wall_x_range=(-40, 5), plate_x=0.0)


def test_creation_order_sorts_along_the_channel_and_keeps_grain_indices(small_packing):
    x, y = small_packing["x"].values, small_packing["y"].values
    order = dem.creation_order(x, y, spatial=True)
    assert sorted(order) == list(range(len(x)))
    rows = np.floor(x[order])
    assert np.all(np.diff(rows) >= 0), "rows along the channel in order"
    assert list(dem.creation_order(x, y, spatial=False)) == list(range(len(x)))
    c = _chute(small_packing, FAST)
    st = c.state()
    np.testing.assert_array_equal(st["x"], x)   # grain i is still grain i
    np.testing.assert_array_equal(st["y"], y)


def test_hash_and_spatial_order_are_deterministic_and_conserve_the_grains(small_packing):
    a, b = _chute(small_packing, FAST), _chute(small_packing, FAST)
    a.step(400)
    b.step(400)
    sa, sb = a.state(), b.state()
    for k in sa:
        np.testing.assert_array_equal(sa[k], sb[k])
    assert len(sa["x"]) == len(small_packing["x"])
    assert np.all(np.abs(sa["y"]) < 4.0)


def test_speed_settings_settle_to_the_same_weight_on_the_plate(small_packing):
    """Both solver orders carry the column's weight minus the wall friction the same way
    within a few percent (the static load is history dependent, not exact)."""
    loads = []
    for num in (NUM, FAST):
        c = _chute(small_packing, num)
        c.step(1500)
        ct = c.contacts()
        loads.append(-ct["fx"][ct["partner"] == dem.PLATE].sum())
    assert loads[1] == pytest.approx(loads[0], rel=0.1)


def test_numerics_from_params_names_the_speed_keys():
    with pytest.raises(KeyError, match="spatial"):
        dem.Numerics.from_params({"dt": 0.01, "iterations": 20, "collision_slop": 0.005,
                                  "collision_bias": 0.001})


def test_checkpoint_round_trip_restores_the_state_and_resumes_deterministically(small_packing):
    import pickle

    top = float((small_packing["x"] - small_packing["radius"]).min())
    c = dem.Chute(4.0, small_packing["radius"].values, small_packing["x"].values,
                  small_packing["y"].values, (1.0, 0.0), physics(), FAST,
                  wall_x_range=(top - 5, 5), plate_x=0.0, lid_x=top, lid_force=30.0)
    c.set_plate_velocity(0.05)
    c.step(300)
    c.set_lid_force(42.0)
    blob = pickle.dumps(c)
    a, b = pickle.loads(blob), pickle.loads(blob)
    for k, v in c.state().items():
        np.testing.assert_array_equal(a.state()[k], v)
    assert (a.time, a.plate_x, a.lid_x) == (c.time, c.plate_x, c.lid_x)
    assert a.lid.velocity_func.accel * a.lid.mass == pytest.approx(42.0)
    assert a.plate.velocity.x == pytest.approx(0.05)
    a.step(50)
    b.step(50)
    for k, v in a.state().items():
        np.testing.assert_array_equal(b.state()[k], v)


def test_overlap_guard_passes_one_spike_and_stops_a_sustained_overlap():
    where = "simulate w28_t0_lid_free_s7 (t=1105.0)"
    quiet = [0.007] * 220
    assert dem.check_sustained_overlap([], 0.042, 0.03, where) == 1       # the first sample
    assert dem.check_sustained_overlap(quiet, 0.042, 0.03, where) == 1    # one collision
    assert dem.check_sustained_overlap(quiet + [0.042], 0.008, 0.03, where) == 1   # the next
    with pytest.raises(dem.DEMError, match=r"w28_t0_lid_free_s7.*0\.035.*two consecutive"):
        dem.check_sustained_overlap(quiet + [0.031], 0.035, 0.03, where)
    # dt 0.05 at 2b = 16: isolated samples above 3%, 2 in 100, are too many
    spiky = [0.013] * 38 + [0.037] + [0.013] * 30
    with pytest.raises(dem.DEMError, match=r"at 2 of 70 samples \(more than 1%\)"):
        dem.check_sustained_overlap(spiky, 0.034, 0.03, where)
    # ... while a long quiet run may have one in a hundred
    assert dem.check_sustained_overlap([0.01] * 150 + [0.04] + [0.01] * 48, 0.032, 0.03,
                                       where) == 2


def _physics(**wall):
    from chuteflow.engines.pymunk.params import Physics
    return Physics.from_params({"friction_angle_deg": 19.5, "wall_friction_angle_deg": 19.5,
                                "plate_friction_angle_deg": 19.5, "restitution": 0.0,
                                "wall": wall})


@pytest.mark.parametrize("wall,shapes", [({"kind": "rods", "rod_diameter": 1.0}, "circle"),
                                         ({"kind": "rods", "rod_diameter": 2.0,
                                           "rod_spacing": 2.5}, "circle"),
                                         ({"kind": "flat"}, "segment")])
def test_the_walls_follow_their_geometry_and_keep_the_inner_edge_at_b(wall, shapes):
    import pymunk
    from chuteflow.engines.pymunk import geometry
    ph = _physics(**wall)
    space = pymunk.Space()
    geometry.add_walls(space, 5.0, (-10.0, 0.0), 0.3, 0.0, ph.wall_kind, ph.rod_diameter,
                       ph.rod_spacing)
    got = list(space.shapes)
    if shapes == "circle":
        assert all(isinstance(s, pymunk.Circle) for s in got)
        assert {round(s.radius, 9) for s in got} == {0.5 * ph.rod_diameter}
        ys = sorted({round(s.offset.y - np.sign(s.offset.y) * s.radius, 9) for s in got})
        xs = sorted({round(s.offset.x, 9) for s in got})
        assert np.allclose(np.diff(xs), ph.rod_spacing)
    else:
        assert len(got) == 2 and all(isinstance(s, pymunk.Segment) for s in got)
        ys = sorted(round(s.a.y, 9) for s in got)
    assert ys == [-5.0, 5.0]          # inner edges at y = -b, +b whatever the geometry


def test_lammps_walls_follow_the_same_geometry():
    from chuteflow.engines.lammps import script
    rx, ry, d = script.wall_rows(5.0, (-10.0, 0.0), "rods", 2.0, 2.5)
    assert d == 2.0 and np.allclose(np.diff(np.unique(rx)), 2.5)
    assert np.allclose(np.unique(np.abs(ry)) - 0.5 * d, 5.0)
    _fx, fy, fd = script.wall_rows(5.0, (-10.0, 0.0), "flat")
    assert fd == script.FLAT_D and np.allclose(np.unique(np.abs(fy)) - 0.5 * fd, 5.0)
