"""The speed/accuracy trade study (`results/figures/fig_tradeoff.png`) on the smoke config,
in its own copy of the workflow: it needs none of the smoke workflow's files, so it runs
beside test_workflow.py (one test file per pytest-xdist worker)."""
import netcdf_checks
import numpy as np
import pytest
from chuteflow.core import io
from chuteflow.tradeoff import analysis as tradeoff
from conftest import copy_workflow, dry_run_jobs, run_snakemake

pytestmark = pytest.mark.workflow
SMOKE = ("--configfile", "config/smoke.yaml")
TARGET = "results/figures/fig_tradeoff.png"


@pytest.fixture(scope="module")
def tradeoff_wd(tmp_path_factory):
    """A fresh copy; the tests below run in file order: the dry run before the study."""
    return copy_workflow(tmp_path_factory.mktemp("tradeoff"))


def _variant(wd, key: str, value):
    """The smoke overlay with one key (section.name) set to `value`, as a config file."""
    import yaml

    cfg = yaml.safe_load((wd / "config" / "smoke.yaml").read_text())
    section, name = key.split(".")
    cfg.setdefault(section, {})[name] = value
    (wd / "config" / "smoke_variant.yaml").write_text(yaml.safe_dump(cfg))
    return ("--configfile", "config/smoke_variant.yaml")


def test_tradeoff_analysis_points_share_the_dem_run(tradeoff_wd):
    # kernel_1.0 and windows_1 differ from `default` only in the analysis: one run serves all
    jobs = dry_run_jobs(tradeoff_wd, TARGET, *SMOKE)
    assert jobs["tradeoff_run"] == 3 and jobs["tradeoff_point"] == 5


def test_tradeoff_study_records_errors_costs_and_failures(tradeoff_wd):
    run_snakemake(tradeoff_wd, TARGET, *SMOKE)
    d = io.open_dataset(tradeoff_wd / "results/tradeoff/summary.nc", stage="tradeoff")
    names = [str(n) for n in d["point"].values]
    ref = names.index("reference")
    ok = d["failed"].values == 0
    # every point's beta error is its distance from the reference of its scene
    same_scene = ok & (d["reference_point"].values == "reference")
    for i in np.nonzero(same_scene)[0]:
        assert float(d["beta_error"][i]) == pytest.approx(
            abs(float(d["beta"][i]) - float(d["beta"][ref])), abs=1e-12)
    assert np.any(d["u_rms_error"].values[same_scene] > 0)
    assert np.all(d["dem_seconds"].values[ok] > 0)
    assert np.all(np.isfinite(d["u_rms_error"].values[ok]))
    bad = names.index("extreme_dt_0.1")
    assert int(d["failed"][bad]) == 1
    assert "DEMError" in d.attrs["failures_json"]
    # (which point costs less in wall time is a benchmark's question, not a test's: under
    # load, and with steady onsets that differ, the dt-0.005 reference can finish first)
    # analysis-only points: same run, so the same cost; fewer windows cost less
    i_def, i_k, i_w = (names.index(n) for n in ("default", "kernel_1.0", "windows_1"))
    assert float(d["dem_seconds"][i_k]) == float(d["dem_seconds"][i_def])
    assert float(d["dem_seconds"][i_w]) < float(d["dem_seconds"][i_def])
    assert int(d["n_windows"][i_w]) == 1 < int(d["n_windows"][i_def])
    table = tradeoff.markdown_table(d)
    assert "| extreme_dt_0.1 | 8 |" in table and "stopped: kinetic energy" in table
    assert table.count("\n") == len(names) + 1
    # the kernel acts on the coarse-grained stresses (the binned u(y) does not use it)
    assert float(d["momentum_balance_error"][i_k]) != float(d["momentum_balance_error"][i_def])


def test_tradeoff_profile_setting_never_reruns_a_dem_run(tradeoff_wd):
    variant = _variant(tradeoff_wd, "profile.kernel_width", 0.6)
    jobs = dry_run_jobs(tradeoff_wd, TARGET, *variant)
    assert jobs.get("tradeoff_point") == 5 and "tradeoff_run" not in jobs
    jobs = dry_run_jobs(tradeoff_wd, TARGET,
                        *_variant(tradeoff_wd, "simulate.plate_speed", 0.12))
    assert jobs.get("tradeoff_run") == 3


@pytest.fixture(scope="module")
def tradeoff_built(tradeoff_wd):
    run_snakemake(tradeoff_wd, TARGET, *SMOKE)  # a no-op once the study test built it
    return tradeoff_wd


def test_every_unit_of_the_study_parses_and_names_its_scale(tradeoff_built):
    ncs = sorted((tradeoff_built / "results" / "tradeoff").rglob("*.nc"))
    assert {p.parent.name for p in ncs} >= {"runs", "points", "tradeoff"}
    assert netcdf_checks.units_parse_and_name_their_scale(ncs) > 20


@pytest.mark.parametrize("rel", ("runs/default_s1.nc", "points/default.nc", "summary.nc"))
def test_cf_checker_passes_the_study_files(tradeoff_built, rel, tmp_path):
    netcdf_checks.assert_cf_clean(tradeoff_built / "results" / "tradeoff" / rel, tmp_path)
