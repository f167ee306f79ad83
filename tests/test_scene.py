"""Scene and packing ids: the one naming scheme, and the packings scenes share or own."""
import pytest
from chuteflow.core.scene import Scene, SceneError, own_margin_widths, packing_id, parse_packing_id
from chuteflow.pipeline.resources import simulate_runtime_minutes
from chuteflow.simulate import pack
from conftest import copy_workflow, dry_run_outputs, run_snakemake

SCENES = {"blocked_margin_widths": 1.0}


def test_free_scenes_of_a_width_share_one_packing():
    ids = {packing_id(Scene(16, t, 1, "free"), SCENES) for t in (0, 33, 59.2)}
    assert ids == {"w16_lid_s1"}


def test_a_blocked_scene_with_its_own_margin_has_its_own_packing():
    sc = Scene(16, 0, 2, "blocked")
    assert packing_id(sc, SCENES) == "w16_lid_m1_s2"
    assert packing_id(sc, {"blocked_margin_widths": None}) == "w16_lid_s2"
    assert packing_id(sc, {}) == "w16_lid_s2"
    assert own_margin_widths(Scene(16, 0, 2, "free"), SCENES) is None


@pytest.mark.parametrize("sc,m", [(Scene(16, 0, 2, "blocked"), 1.0),
                                  (Scene(28, 0, 3, "blocked", "full"), 2.5),
                                  (Scene(10, 0, 1), None)])
def test_packing_ids_round_trip(sc, m):
    got, margin = parse_packing_id(packing_id(sc, {"blocked_margin_widths": m}))
    assert (got.width, got.column, got.seed, margin) == (sc.width, sc.column, sc.seed, m)


@pytest.mark.parametrize("bad", ["w16_lid", "w16_lid_mx_s1", "w16_top_s1", "16_lid_s1"])
def test_a_bad_packing_name_is_refused_with_the_pattern(bad):
    with pytest.raises(SceneError, match="w<2b>_<lid|full>"):
        parse_packing_id(bad)


def test_own_margin_sets_the_packed_column_and_the_band(smoke_config, tmp_path):
    # the packing of w8_lid_m3_s1 is packed with pack.margin_widths 3: a column of
    # band + 2 x 3 x 2b, its band 3 x 2b from the plate; the cluster runtime follows it
    out = tmp_path / "w8_lid_m3_s1.nc"
    pack.run("w8_lid_m3_s1", smoke_config, str(out))
    import xarray as xr
    with xr.open_dataset(out) as ds:
        p = smoke_config["pack"]
        margin = max(p["margin_min"], 3 * 8)
        assert ds.attrs["measure_margin"] == margin and ds.attrs["margin_widths"] == 3.0
        assert ds.attrs["title"].endswith("w8_lid_m3_s1")
        # settled below the packed height the grains were counted for
        assert 0.9 * (p["measure_height"] + 2 * margin) < ds.attrs["column_height"] \
            < 1.1 * (p["measure_height"] + 2 * margin)
    cfg = {**smoke_config, "scenes": {**smoke_config["scenes"], "blocked_margin_widths": 3.0}}
    sim = smoke_config["simulate"]
    assert simulate_runtime_minutes(cfg, Scene(8, 0, 1, "blocked"), sim) >= \
        simulate_runtime_minutes(cfg, Scene(8, 0, 1, "free"), sim)


@pytest.mark.workflow
def test_the_blocked_scene_packs_its_own_column_and_free_scenes_keep_theirs(tmp_path):
    wd = copy_workflow(tmp_path)
    (wd / "config" / "blocked.yaml").write_text(
        "scenes: {widths: [10, 16], tilts: [0], tilt_width: 16, seeds: [1], column: lid,\n"
        "         blocked_widths: [16], blocked_margin_widths: 1.0}\n")
    outs = dry_run_outputs(wd, "--configfile", "config/blocked.yaml")
    packs = {o for o in outs if "/packings/" in o}
    assert packs == {"results/packings/w10_lid_s1.nc", "results/packings/w16_lid_s1.nc",
                     "results/packings/w16_lid_m1_s1.nc"}
    assert "results/runs/w16_t0_lid_blocked_s1.nc" in outs


@pytest.mark.workflow
def test_the_shared_margin_is_no_parameter_of_a_packing_with_its_own(tmp_path):
    # pack.margin_widths re-packs the packings that use it, not the blocked scene's own
    wd = copy_workflow(tmp_path)
    smoke = (wd / "config" / "smoke.yaml").read_text()
    smoke = smoke.replace("  seeds: [1]\n", "  seeds: [1]\n  blocked_widths: [8]\n"
                          "  blocked_margin_widths: 1.0\n")
    assert "blocked_widths: [8]" in smoke
    (wd / "config" / "smoke.yaml").write_text(smoke)
    packs = ["results/packings/w8_lid_s1.nc", "results/packings/w8_lid_m1_s1.nc"]
    run_snakemake(wd, *packs, "--configfile", "config/smoke.yaml")   # (targets first)
    assert dry_run_outputs(wd, *packs, "--configfile", "config/smoke.yaml") == set()
    (wd / "config" / "smoke.yaml").write_text(smoke.replace("margin_widths: 0.5",
                                                            "margin_widths: 0.6"))
    again = dry_run_outputs(wd, *packs, "--configfile", "config/smoke.yaml")
    assert "results/packings/w8_lid_s1.nc" in again
    assert "results/packings/w8_lid_m1_s1.nc" not in again


def test_a_lammps_runs_cluster_runtime_follows_its_own_step_and_ranks(smoke_config):
    # LAMMPS steps 20-50x as often as pymunk: its runtime comes from its own dt, per rank
    from chuteflow.core.scene import scene_params
    sim = {**smoke_config["simulate"], "engine": "lammps", "lammps_wide": [],
           "lammps": {**smoke_config["simulate"]["lammps"], "dt": 5e-5}}
    sc = Scene(44, 0, 1, "free", "full")
    one = simulate_runtime_minutes(smoke_config, sc, scene_params(sim, 44, column="full"))
    two = simulate_runtime_minutes(smoke_config, sc, scene_params(
        {**sim, "lammps": {**sim["lammps"], "ranks": 2}}, 44, column="full"))
    half_dt = simulate_runtime_minutes(smoke_config, sc, scene_params(
        {**sim, "lammps": {**sim["lammps"], "dt": 2.5e-5}}, 44, column="full"))
    assert one > 30 and two == pytest.approx(one / 2, rel=0.02)
    assert half_dt == pytest.approx(2 * one, rel=0.02)


def test_a_packings_cluster_runtime_follows_its_grains(smoke_config):
    # a tall packing settles for minutes to an hour: its runtime grows with its grains and
    # settle limit (a fixed 15 min would have SLURM kill the 2b = 44 full column's, 44 min)
    from chuteflow.core.scene import SceneError
    from chuteflow.pipeline.resources import pack_runtime_minutes
    cfg = {**smoke_config, "pack": {**smoke_config["pack"], "margin_widths": 2.0,
                                    "full_janssen_lengths": 4}}
    small, lid, lid3, full = (pack_runtime_minutes(cfg, p) for p in (
        "w8_lid_s1", "w44_lid_s1", "w44_lid_m3_s1", "w44_full_s1"))
    assert small == 15 and 15 < lid < lid3 < full
    longer = {**cfg, "pack": {**cfg["pack"], "max_settle_time": 2 * cfg["pack"]["max_settle_time"]}}
    assert pack_runtime_minutes(longer, "w44_full_s1") == pytest.approx(2 * full, abs=1)
    with pytest.raises(SceneError, match="w44_tall_s1"):
        pack_runtime_minutes(cfg, "w44_tall_s1")
