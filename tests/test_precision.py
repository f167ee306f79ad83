"""Runs that measure until a stated precision of beta and u(y) (`simulate.precision`)."""
import copy
import math

import numpy as np
import pytest
from chuteflow import simulate
from chuteflow.core.scene import Scene
from chuteflow.core.shearzone import plug_parabola
from chuteflow.simulate import pack


def profiles(n, noise, seed=0):
    rng = np.random.default_rng(seed)
    y = np.arange(-7.5, 8.0, 1.0)
    truth = plug_parabola(y, 8.0, 1.1, 0.4 / 16, 4.0)
    return y, [truth + rng.normal(0, noise, len(y)) for _ in range(n)]


def test_standard_errors_fall_as_one_over_root_windows_and_decide_met():
    y, profs = profiles(16, 0.03)
    t = simulate.PrecisionTarget({"run_beta_se": 0.2, "run_u_se": 0.02}, 8.0, True, y)
    assert t.active
    t.add(profs[0])
    assert not t.reached()["met"]  # one window has no scatter to judge by
    ses = []
    for p in profs[1:]:
        t.add(p)
        ses.append(t.reached()["u_se"])
    assert ses[-1] == pytest.approx(0.03 / math.sqrt(16), rel=0.35)
    assert ses[-1] < ses[2]
    assert t.reached()["met"] and t.windows_needed() <= 16
    t.reset()
    assert t.reached()["windows"] == 0
    assert not simulate.PrecisionTarget({}, 8.0, True, y).active


def test_windows_needed_grows_with_a_tighter_target():
    y, profs = profiles(4, 0.05)
    loose = simulate.PrecisionTarget({"run_u_se": 0.05}, 8.0, True, y)
    tight = simulate.PrecisionTarget({"run_u_se": 0.005}, 8.0, True, y)
    for p in profs:
        loose.add(p)
        tight.add(p)
    assert tight.windows_needed() > 10 * loose.windows_needed() / 2


def test_each_seed_gets_its_share_of_the_combined_target():
    sim = {"numerics": {"dt": 0.01}, "precision": {"beta_se": 0.15, "u_se": 0.0}}
    p = simulate.scene_params(sim, 16.0, n_seeds=4)["precision"]
    assert p["run_beta_se"] == pytest.approx(0.3) and p["run_u_se"] == 0.0
    off = simulate.scene_params({"numerics": {}, "precision": {"beta_se": 0.0, "u_se": 0.0}}, 16)
    assert "run_beta_se" not in off["precision"]  # no target: the section is unchanged


@pytest.fixture(scope="module")
def packing(smoke_config):
    return pack.make_packing(Scene(8, 0, 1), smoke_config["pack"], smoke_config["physics"])


def test_an_unreachable_target_runs_to_the_cap_and_says_so(packing, smoke_config):
    sim = copy.deepcopy(smoke_config["simulate"])
    sim.update(max_travel=45.0, precision={"run_beta_se": 1e-6, "run_u_se": 0.0,
                                           "beta_se": 1e-6, "u_se": 0.0})
    run = simulate.run_scene(Scene(8, 0, 1), packing, smoke_config["physics"], sim)
    assert run.attrs["steady"] == 1
    assert run.attrs["precision_met"] == 0 and run.attrs["precision_capped"] == 1
    assert run.attrs["total_travel"] == pytest.approx(45.0, abs=sim["window_travel"])
    assert int(run["window_steady"].sum()) > sim["measure_windows"]


@pytest.fixture(scope="module")
def loose_run(packing, smoke_config):
    """A run with a target it meets at once (made once for the two tests below)."""
    sim = copy.deepcopy(smoke_config["simulate"])
    sim.update(precision={"run_beta_se": 0.0, "run_u_se": 10.0, "beta_se": 0.0, "u_se": 10.0})
    return simulate.run_scene(Scene(8, 0, 1), packing, smoke_config["physics"], sim), sim


def test_a_loose_target_stops_at_measure_windows(loose_run):
    run, sim = loose_run
    assert run.attrs["precision_met"] == 1 and run.attrs["precision_capped"] == 0
    assert int(run["window_steady"].sum()) == sim["measure_windows"]
    assert run.attrs["precision_u_se"] <= 10.0


def test_the_profile_records_what_each_seed_reached(loose_run, smoke_config):
    from chuteflow.profile import coarse as profile
    run, _ = loose_run
    pr = profile.coarse_grain_run(run, smoke_config["profile"])
    ds = profile.combine([pr], [1], [dict(run.attrs)], smoke_config["profile"])
    assert ds.attrs["precision_met_all"] == 1
    assert float(ds.attrs["precision_target_u_se"]) == 10.0
