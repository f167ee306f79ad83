"""The LAMMPS engine (simulate.engine: lammps) behind the pymunk Chute's interface: the same
run file, disk masses and inertia, a settled column's force balance, overlaps, flow, and the
profile stage on its run file unchanged.  Tiny scenes (2b = 8, 112 grains)."""
import copy
import io
import math
import pickle

import numpy as np
import pytest
from chuteflow import simulate
from chuteflow.core.io import provenance, write_dataset
from chuteflow.core.scene import Scene
from chuteflow.engines import lammps as dem_lammps
from chuteflow.engines import pymunk as dem
from chuteflow.simulate import pack
from chuteflow.stages import profile as profile_stage
from conftest import assert_same_run_contract, require_lammps_wheel

require_lammps_wheel()

SCENE = "w8_t0_lid_free_s1"
TAN = math.tan(math.radians(19.5))
PHYSICS = dem.Physics(friction=TAN, wall_friction=TAN, plate_friction=TAN)


@pytest.fixture(scope="module")
def packing(smoke_config):
    sc = Scene.parse(SCENE)
    pk = pack.make_packing(Scene(sc.width, 0, sc.seed, column=sc.column), smoke_config["pack"],
                           smoke_config["physics"], log=io.StringIO())
    pk.attrs.update(provenance("pack", {"pack": smoke_config["pack"]}, 0.0))
    return pk


def _run(smoke_config, packing, engine):
    sim = {**copy.deepcopy(smoke_config["simulate"]), "engine": engine}
    if engine == "lammps":
        # 112 soft grains in 3-d windows are stick-slip (window flux 0.93-1.10, plate load
        # +-15% window to window): the smoke tolerances (flux 5%, profile 20%, servo balance
        # 6%) then decide steady state by chance, so this engine test asks for flow within
        # 10%, profiles within 30% and the plate's reaction within 25% of the lid's load
        sim.update(steady_flux_tol=0.1, steady_profile_tol=0.3, steady_loss_tol=0.15,
                   lid_servo={**sim["lid_servo"], "balance_tol": 0.25})
    return simulate.run_scene(Scene.parse(SCENE), packing, smoke_config["physics"], sim,
                              io.StringIO())


@pytest.fixture(scope="module")
def runs(smoke_config, packing):
    return _run(smoke_config, packing, "lammps"), _run(smoke_config, packing, "pymunk")


def _numerics(smoke_config):
    return dem_lammps.LammpsNumerics.from_params(smoke_config["simulate"]["lammps"])


def test_lammps_run_file_has_pymunks_variables_and_attributes(runs):
    lmp, pym = runs
    assert_same_run_contract(lmp, pym, pym.data_vars)
    assert lmp.attrs["engine"] == "lammps" and pym.attrs["engine"] == "pymunk"


def test_lammps_run_flows_steadily_with_overlaps_below_the_guard(runs):
    ds = runs[0]
    assert ds.attrs["steady"] == 1
    meas = ds["window_steady"].values == 1
    assert abs(ds["window_flux"].values[meas].mean() - 1) < 0.05   # eq. 1
    assert float(ds["overlap_max"].max()) < 0.03                    # pymunk's production guard
    assert float(ds["overlap_mean"].mean()) < 0.005
    # the column follows the plate: the lid moved down the channel with it
    lid = ds["lid_x"].values
    assert lid[-1] - lid[0] > 0.8 * (ds["plate_x"].values[-1] - ds["plate_x"].values[0])


def test_profile_stage_runs_on_a_lammps_run_file(runs, smoke_config, tmp_path):
    ds = runs[0].copy()
    ds.attrs.update(wall_seconds=1.0)
    path = tmp_path / f"{SCENE}.nc"
    write_dataset(ds, path)
    prof, _ = profile_stage.profile_of_runs([str(path)], smoke_config["profile"], log=io.StringIO(),
                                      stage=None)
    u = prof["u"].values
    assert np.all(np.isfinite(u)) and abs(np.mean(u) - 1) < 0.1


def test_grain_masses_are_disk_masses(packing, smoke_config):
    r = packing["radius"].values
    ch = dem_lammps.LammpsChute(4.0, r, packing["x"].values, packing["y"].values, (1.0, 0.0),
                                PHYSICS, _numerics(smoke_config), (-20.0, 5.0), 0.0)
    ids = ch._ids()
    rmass = np.asarray(ch.lmp.numpy.extract_atom("rmass"))
    grain = ids <= ch.n
    np.testing.assert_allclose(rmass[grain], math.pi * r[ids[grain] - 1] ** 2, rtol=1e-12)
    np.testing.assert_allclose(ch.mass, math.pi * r ** 2)


def test_disk_inertia_is_half_m_r_squared(smoke_config):
    """A disk sliding across the resting plate: the torque over its spin-up gives
    I = m r^2 / 2 (pymunk's moment_for_circle; LAMMPS' default would be a sphere's 2/5)."""
    r, v0 = 0.5, 0.5
    ch = dem_lammps.LammpsChute(4.0, np.array([r]), np.array([-r]), np.array([-2.0]),
                                (1.0, 0.0), PHYSICS, _numerics(smoke_config), (-5.0, 5.0), 0.0,
                                velocity=(np.zeros(1), np.full(1, v0)))

    def torque():   # the torque LAMMPS applied (pair/local's tangential forces differ: README)
        return float(ch._grain_array("torque")[0, 2]), float(ch.state()["omega"][0])

    ch.step(200)
    tau0, w0 = torque()
    ch.step(1)
    tau1, w1 = torque()
    assert abs(tau0) > 0.01   # sliding: friction spins it up
    inertia = 0.5 * (tau0 + tau1) * ch.numerics.dt / (w1 - w0)
    assert inertia == pytest.approx(0.5 * ch.mass[0] * r ** 2, rel=0.02)


def test_settled_column_weight_is_carried_by_walls_and_plate(packing, smoke_config):
    r, x = packing["radius"].values, packing["x"].values
    top, f_lid = float(np.min(x - r)), 20.0
    ch = dem_lammps.LammpsChute(4.0, r, x, packing["y"].values, (1.0, 0.0), PHYSICS,
                                _numerics(smoke_config), (top - 5.0, 5.0), 0.0, lid_x=top,
                                lid_force=f_lid)
    ch.step(int(round(10.0 / ch.numerics.dt)))
    ct = ch.contacts()
    force = {code: ct["fx"][ct["partner"] == code].sum() for code in (dem.WALL, dem.PLATE, dem.LID)}
    weight = float(ch.mass.sum())
    # pymunk's signs: walls and plate push the grains up (against gravity +x), the lid down
    assert force[dem.WALL] < 0 and force[dem.PLATE] < 0
    assert force[dem.LID] == pytest.approx(f_lid, rel=0.02)
    assert -(force[dem.WALL] + force[dem.PLATE]) == pytest.approx(weight + f_lid, rel=0.02)
    ov = ct["overlap"] / (2 * r[ct["a"]])
    assert ov.max() < 0.03 and ov.mean() < 0.005
    d = dem.check_state(ch.state(), ct, ch, "test", overlap_max=0.03, ke_max=1.0,
                        x_top=ch.lid_x)
    assert d["ke_mean"] < 1e-6


def _flowing_chute(packing, smoke_config):
    """The 2b = 8 packing under a lid of 30, the plate receding at 0.1."""
    r, x = packing["radius"].values, packing["x"].values
    top = float(np.min(x - r))
    ch = dem_lammps.LammpsChute(4.0, r, x, packing["y"].values, (1.0, 0.0), PHYSICS,
                                _numerics(smoke_config), (top - 5.0, 10.0), 0.0, lid_x=top,
                                lid_force=30.0)
    ch.set_plate_velocity(0.1)
    return ch


def test_checkpoint_round_trip_rebuilds_the_chute(packing, smoke_config):
    ch = _flowing_chute(packing, smoke_config)
    ch.step(2000)
    back = pickle.loads(pickle.dumps(ch))
    for key, val in ch.state().items():
        np.testing.assert_allclose(back.state()[key], val, rtol=0, atol=1e-12)
    assert back.plate_x == pytest.approx(ch.plate_x) and back.lid_x == pytest.approx(ch.lid_x)
    assert back.time == ch.time
    back.step(2000)
    ch.step(2000)
    assert back.plate_x == pytest.approx(ch.plate_x, abs=1e-9)   # same plate drive
    assert np.abs(back.state()["x"] - ch.state()["x"]).max() < 0.05


def test_exported_contact_forces_are_the_applied_ones_grain_by_grain(packing, smoke_config):
    """Newton grain by grain in a flowing column (sliding contacts included): the contacts
    pair/local exports, plus gravity, sum to the force LAMMPS applied to each grain."""
    ch = _flowing_chute(packing, smoke_config)
    ch.step(3000)
    ct = ch.contacts()
    applied = ch._grain_array("f")
    grain = ct["partner"] >= 0
    for k, (key, g) in enumerate((("fx", 1.0), ("fy", 0.0))):
        f = np.bincount(ct["a"], weights=ct[key], minlength=ch.n)
        f -= np.bincount(ct["partner"][grain], weights=ct[key][grain], minlength=ch.n)
        resid = applied[:, k] - (f + ch.mass * g)
        assert np.abs(resid).max() < 1e-9 * max(1.0, np.abs(applied).max()), key


def test_lammps_runs_the_free_surface_column_with_its_band_far_below_the_surface(smoke_config):
    """`column: full` in LAMMPS (as test_dem's pymunk test): no lid, the band at the lid
    scene's distance from the plate, steady flow at eq. 1 with overlaps below the guard."""
    cfg = copy.deepcopy(smoke_config)
    cfg["pack"]["full_height"] = 24.0
    sc = Scene(8, 0, 1, "free", "full")
    pk = pack.make_packing(sc, cfg["pack"], cfg["physics"], log=io.StringIO())
    sim = {**cfg["simulate"], "engine": "lammps", "steady_flux_tol": 0.1,
           "steady_profile_tol": 0.3, "steady_loss_tol": 0.15}  # stick-slip: as _run's
    ds = simulate.run_scene(sc, pk, cfg["physics"], sim, io.StringIO())
    assert ds.attrs["engine"] == "lammps" and ds.attrs["column"] == "full"
    assert np.all(np.isnan(ds["lid_x"].values))   # a free surface
    assert ds.attrs["band_h_lo"] == pytest.approx(pk.attrs["measure_margin"])
    assert pk.attrs["column_height"] - ds.attrs["band_h_hi"] > 2 * pk.attrs["measure_margin"]
    assert ds.attrs["steady"] == 1
    meas = ds["window_steady"].values == 1
    assert abs(ds["window_flux"].values[meas].mean() - 1) < 0.1
    assert float(ds["overlap_max"].max()) < 0.03
