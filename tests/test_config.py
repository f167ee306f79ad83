"""Bad configs are refused before any job runs, with a message naming the key."""
import copy
from pathlib import Path

import pytest
import yaml
from chuteflow.core.config import ConfigError, check, results_root
from chuteflow.pipeline import configdoc
from conftest import ROOT, copy_workflow, dry_run_outputs, run_snakemake
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

SCHEMA = str(ROOT / "config" / "schema" / "config.schema.yaml")


def _set(cfg, path, value):
    keys = path.split(".")
    d = cfg
    for k in keys[:-1]:
        d = d[k]
    if value is KeyError:
        del d[keys[-1]]
    else:
        d[keys[-1]] = value
    return cfg


BAD = [  # (dotted key, bad value, text the message must contain)
    ("simulate.plate_sped", 0.1, "plate_sped"),                       # unknown key
    ("bogus_section", {}, "bogus_section"),
    ("simulate.plate_speed", "fast", "plate_speed"),                  # wrong types
    ("simulate.numerics.iterations", 2.5, "iterations"),
    ("scenes.seeds", "1", "seeds"),
    ("scenes.blocked_margin_widths", -1.0, "blocked_margin_widths"),
    ("scenes.blocked_margin_widths", 1e-5, "blocked_margin_widths"),   # no packing name
    ("scenes.blocked_margin_widths", 1.2345678, "blocked_margin_widths"),
    ("profile.allow_unsteady", "no", "allow_unsteady"),
    ("scenes.widths", [-16], "widths"),                               # out of range
    ("scenes.widths", [2], "widths"),
    ("scenes.widths", [], "widths"),
    ("scenes.seeds", [], "seeds"),
    ("scenes.tilts", [90], "tilts"),
    ("scenes.tilts", [-5], "tilts"),
    ("physics.friction_angle_deg", -3, "friction_angle_deg"),
    ("physics.wall_friction_angle_deg", 95, "wall_friction_angle_deg"),
    ("physics.restitution", 1.5, "restitution"),
    ("physics.fraction_small", 1.2, "fraction_small"),
    ("physics.grain_diameters", [0.8], "grain_diameters"),
    ("simulate.numerics.dt", 0, "dt"),
    ("simulate.numerics.collision_bias", 1.0, "collision_bias"),
    ("simulate.plate_speed", -0.1, "plate_speed"),
    ("profile.kernel", "box", "kernel"),
    ("model.phi_source", "guess", "phi_source"),
    ("scenes.column", "tall", "column"),
    ("fit.n_boot", -1, "n_boot"),
    ("figures.dpi", 5, "dpi"),
    ("simulate", KeyError, "simulate"),                              # missing section
    ("physics.grain_diameters", [3.0, 4.0], "grain_diameters"),       # grains > gap
    ("physics.grain_diameters", [1.2, 0.8], "grain_diameters"),       # contradictory
    ("scenes.tilts", [75], "wall_friction_angle_deg"),                # beyond flow limit
    ("model.calibration_width", 99, "calibration_width"),             # names no scene
    ("simulate.max_travel", 5.0, "max_travel"),                       # contradictory
    ("pack.packed_fraction", 0.4, "loose_fraction"),
    ("pack.margin_max", 2.0, "margin_max"),                            # below margin_min
    ("simulate.max_travel", 1.0e6, "windows per run"),                 # window ids overflow
    ("simulate.lammps_wide", [{"min_width": 24, "kn": -3.0e4}], "kn"),  # a tier's stiffness
    ("simulate.lammps_wide", [{"kn": 3.0e4}], "min_width"),           # a tier without its bins
    ("simulate.lammps_wide", [{"min_width": 24, "kt": 1.0}], "kt"),     # a key no tier has
    ("physics.wall", {"kind": "rods", "rod_diameter": 1.0, "rod_spacing": 0.5}, "rod_spacing"),
    ("physics.wall", {"kind": "rods", "rod_diameter": 1.0, "rod_spacing": 2.0}, "rod_spacing"),
    ("physics.wall", {"kind": "velcro"}, "velcro"),
    ("physics.wall", {"kind": "rods", "rod_diameter": -1.0}, "rod_diameter"),
    ("ngf", {"phi_deg": 18.0, "stresses": "measured", "grid_points": 801,
             "parameters": "measured", "rheology": "data/no_such_file.nc"}, "ngf.rheology"),
    # a fixed wide-bin speed would replace an overlay's plate speed silently
    ("simulate.wide_numerics", {"min_width": 40, "plate_speed": 0.1}, "plate_speed_scale"),
    ("simulate.wide_numerics", {"min_width": 40, "plate_speed_scale": -1}, "plate_speed_scale"),
]


@pytest.mark.parametrize("key,value,needle", BAD, ids=[f"{k}={v}" for k, v, _ in BAD])
def test_bad_config_is_refused_naming_the_key(cfg, key, value, needle):
    bad = _set(copy.deepcopy(cfg), key, value)
    with pytest.raises((WorkflowError, ConfigError)) as exc:
        validate(bad, SCHEMA)
        check(bad)
    assert needle in str(exc.value)


def test_good_configs_pass(cfg):
    from chuteflow.core.config import merge

    base = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for path in sorted((ROOT / "config").glob("*.yaml")):   # every preset, over the default
        c = merge(base, yaml.safe_load(path.read_text()) or {})
        validate(c, SCHEMA)
        check(c)


def test_paper_overlay_is_a_valid_config_with_enough_statistics():
    from snakemake.utils import update_config
    c = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    update_config(c, yaml.safe_load((ROOT / "config" / "paper.yaml").read_text()))
    validate(c, SCHEMA)
    check(c)
    assert len(c["scenes"]["seeds"]) >= 4 and c["simulate"]["measure_windows"] >= 6
    assert c["scenes"]["widths"] == [10, 16, 28, 44]  # only statistics change


def test_a_missing_key_is_named(cfg):
    del cfg["simulate"]["progress_seconds"]
    with pytest.raises(Exception, match="progress_seconds"):
        validate(cfg, SCHEMA)


def test_schema_fills_the_per_point_defaults(cfg):
    cfg["tradeoff"]["points"] = [{"name": "p", "width": 8}]
    validate(cfg, SCHEMA)
    assert cfg["tradeoff"]["points"][0]["seeds"] == [1]


def _schema_keys():
    schema = yaml.safe_load(Path(SCHEMA).read_text())
    return list(configdoc.iter_keys(schema, schema["$defs"]))


def test_every_schema_key_has_a_description():
    keys = _schema_keys()
    assert len(keys) > 80
    undocumented = [".".join(p) for p, s, _ in keys if len(s.get("description", "")) < 10]
    assert undocumented == []


def test_config_yaml_is_the_one_source_of_defaults():
    full = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for path, s, optional in _schema_keys():
        dotted = ".".join(path)
        if "[]" in path:   # per-point keys: only the schema can hold their defaults
            continue
        assert "default" not in s, f"{dotted}: a schema default would be a second copy"
        if optional:       # e.g. simulate.wide_numerics.iterations: absent = not overridden
            continue
        node = full
        for k in path:
            assert k in node, f"{dotted}: not set in config/config.yaml (no default anywhere)"
            node = node[k]


def test_config_readme_is_generated_from_the_schema():
    text = (ROOT / "config" / "README.md").read_text()
    assert text == configdoc.markdown(), ("config/README.md is stale: "
                                          "python -m chuteflow config-doc > config/README.md")
    for path, _, _ in _schema_keys():
        key = ".".join(path[1:]).replace(".[].", "[].")
        assert not key or f"`{key}`" in text, key


@pytest.mark.workflow
@pytest.mark.parametrize("key,value,needle", [
    # every bad value is refused by validate/check (BAD above); here only that Snakemake
    # calls both before any job: one schema error, one of check()'s cross-key errors
    ("simulate.plate_sped", 0.1, "plate_sped"),
    ("physics.grain_diameters", [3.0, 4.0], "grain_diameters"),
])
def test_snakemake_fails_before_any_job(tmp_path, cfg, key, value, needle):
    wd = copy_workflow(tmp_path)
    bad = _set(copy.deepcopy(cfg), key, value)
    (wd / "config" / "config.yaml").write_text(yaml.safe_dump(bad))
    res = run_snakemake(wd, "-n", check=False)
    assert res.returncode != 0
    assert needle in res.stdout + res.stderr
    assert not (wd / "results").exists()


@pytest.mark.workflow
def test_presets_write_below_their_own_results_root(tmp_path):
    # a named preset (run_name) writes below results/<run_name>/, the default below results/
    wd = copy_workflow(tmp_path)
    widths = dry_run_outputs(wd, "--configfile", "config/widths.yaml")
    assert widths and all(o.startswith("results/widths/") for o in widths)
    default = dry_run_outputs(wd)
    assert default and not any(o.startswith("results/widths/") for o in default)
    assert all(o.startswith("results/") for o in default)


@pytest.mark.parametrize("name", ["a/b", "..", "."])
def test_a_run_name_that_is_not_a_folder_name_is_refused(name):
    with pytest.raises(ConfigError, match="run_name"):
        results_root({"run_name": name})
    assert results_root({"run_name": ""}) == "results/"
    assert results_root({"run_name": "paper"}) == "results/paper/"


def test_a_target_for_a_scene_the_config_does_not_hold_names_what_it_holds():
    """`results/fits/w0_t0_lid_free.nc` (or tilt 95) is refused naming the config's widths,
    tilts and groups, not with a KeyError inside an input function."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    snakemake = Path(sys.executable).parent / "snakemake"
    for target in ("results/fits/w0_t0_lid_free.nc", "results/fits/w8_t95_lid_free.nc"):
        res = subprocess.run([str(snakemake), target, "-n", "--nolock", "--cores", "1",
                              "--configfile", "config/smoke.yaml"], cwd=root,
                             capture_output=True, text=True)
        out = res.stdout + res.stderr
        assert res.returncode != 0
        assert "no such scene group in this config" in out and "widths [8, 10]" in out, out
        assert "KeyError" not in out


@pytest.mark.parametrize("change,needle", [
    ({"simulate.engine": "pymunk"}, "simulate.engine: lammps"),
    ({"scenes.tilts": [0, 45]}, "vertical bins only"),
    ({"scenes.blocked_widths": [16]}, "blocked_widths"),
    ({"simulate.periodic.length": 12}, "simulate.periodic.length"),
    ({"simulate.periodic.length": 20.5}, "whole number of rods"),
])
def test_a_periodic_column_it_cannot_run_is_refused_naming_the_key(cfg, change, needle):
    c = _set(copy.deepcopy(cfg), "scenes.column", "periodic")
    c = _set(_set(_set(c, "scenes.tilts", []), "simulate.engine", "lammps"), "scenes.widths",
             [8, 16])
    c["scenes"]["tilt_width"] = 16
    c["model"]["calibration_width"] = 16
    validate(c, SCHEMA)
    check(c)                                                 # the good one passes
    for key, value in change.items():
        c = _set(c, key, value)
    with pytest.raises((WorkflowError, ConfigError)) as exc:
        validate(c, SCHEMA)
        check(c)
    assert needle in str(exc.value)


@pytest.mark.workflow
def test_a_periodic_config_runs_no_packing_and_its_own_simulate_rule(tmp_path):
    from conftest import dry_run_jobs
    wd = copy_workflow(tmp_path)
    jobs = dry_run_jobs(wd, "--configfile", "config/periodic.yaml")
    assert "pack" not in jobs and "simulate" not in jobs
    assert jobs["simulate_periodic"] == 4 * 4 and jobs["profile"] == 4 and jobs["fit_scene"] == 4
    lid = dry_run_jobs(wd, "--configfile", "config/lammps.yaml")
    assert "simulate_periodic" not in lid and lid["simulate"] == 8 and lid["pack"] == 8
