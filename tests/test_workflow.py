"""The smoke workflow end to end, and selective reruns read from `snakemake -n`."""
import os
import shutil
import subprocess

import netcdf_checks
import pytest
import xarray as xr
from chuteflow.core import io
from conftest import copy_workflow, dry_run_jobs, dry_run_outputs, run_snakemake

pytestmark = pytest.mark.workflow
SMOKE = ("--configfile", "config/smoke.yaml")


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    wd = copy_workflow(tmp_path_factory.mktemp("smoke"))
    # Import the package from the copy so code-change tests edit what the rules run.
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PYTHONPATH", str(wd / "workflow") + os.pathsep + os.environ.get("PYTHONPATH", ""))
        run_snakemake(wd, *SMOKE)
        yield wd


def test_every_output_exists_and_is_self_describing(smoke_run):
    res = smoke_run / "results"
    ncs = sorted(res.rglob("*.nc"))
    stages = {p.parent.name for p in ncs}
    assert {"packings", "runs", "profiles", "fits", "model"} <= stages
    for p in ncs:
        ds = xr.open_dataset(p, engine=io.ENGINE)
        assert io.check_self_describing(ds) == [], p
        for key in ("title", "source", "history", "params_json", "versions_json",
                    "git_commit", "git_dirty", "wall_seconds", "host", "stage"):
            assert key in ds.attrs, (p, key)
        ds.close()
    for name in ("fig05_velocity", "fig06_beta", "fig11_model_widths", "fig13_model_tilts"):
        assert (res / "figures" / f"{name}.png").stat().st_size > 5000
    assert (res / "summary.csv").read_text().count("\n") > 8
    assert not list(res.rglob(".*tmp*")), "temporary files left behind"


def test_the_reports_tables_have_a_row_per_scene_and_per_run(smoke_run):
    import csv

    res = smoke_run / "results"
    widths = list(csv.DictReader((res / "tables" / "widths.csv").open()))
    runs = list(csv.DictReader((res / "tables" / "runs.csv").open()))
    assert sorted(r["scene"] for r in widths) == sorted(p.stem for p in (res / "fits").glob("w*.nc"))
    assert sorted(r["run"] for r in runs) == sorted(p.stem for p in (res / "runs").glob("*.nc"))
    assert all(r["state"] == "steady" and float(r["largest overlap (% d)"]) > 0 for r in runs)
    assert all(" ± " in r["β (d)"] for r in widths)


def test_profiles_carry_their_checks(smoke_run):
    ds = io.open_dataset(smoke_run / "results/profiles/w10_t0_lid_free.nc", stage="profile")
    assert int(ds["flux_check"]) == 1
    assert abs(float(ds["flux"]) - 1) < 0.05
    assert float(ds["momentum_balance_error"]) < 0.3   # tiny smoke bins: loose
    assert float(ds["sigma_y_spread"]) < 0.5


def test_nothing_changed_lists_nothing(smoke_run):
    assert dry_run_jobs(smoke_run, *SMOKE) == {}


def _variant(wd, key: str, value):
    """The smoke overlay with one key (section.name) set to `value`, as a config file."""
    import yaml

    cfg = yaml.safe_load((wd / "config" / "smoke.yaml").read_text())
    section, name = key.split(".")
    cfg.setdefault(section, {})[name] = value
    (wd / "config" / "smoke_variant.yaml").write_text(yaml.safe_dump(cfg))
    return ("--configfile", "config/smoke_variant.yaml")


UPSTREAM = {"pack", "simulate", "profile"}


def test_fit_setting_reruns_fits_and_figures_only(smoke_run):
    variant = _variant(smoke_run, "fit.n_boot", 60)
    jobs = dry_run_jobs(smoke_run, *variant)
    assert {"fit_scene", "beta_vs_width", "claims", "figure"} <= set(jobs)
    assert not UPSTREAM & set(jobs)
    outs = dry_run_outputs(smoke_run, *variant)
    assert {"results/figures/fig05_velocity.png", "results/figures/fig06_beta.png"} <= outs
    assert "results/figures/fig09_force_network.png" not in outs   # reads a DEM run only


def test_dem_numeric_reruns_simulate_and_downstream_not_pack(smoke_run):
    jobs = dry_run_jobs(smoke_run, *_variant(smoke_run, "simulate.plate_speed", 0.12))
    assert {"simulate", "profile", "fit_scene", "model_fit", "model_predict", "claims"} <= set(jobs)
    assert "pack" not in jobs


def test_figure_setting_reruns_only_figures(smoke_run):
    jobs = dry_run_jobs(smoke_run, *_variant(smoke_run, "figures.dpi", 90))
    assert jobs and all(j.startswith("fig") or j == "claims" for j in jobs)


def test_ngf_setting_never_reruns_the_eyring_model(smoke_run):
    jobs = dry_run_jobs(smoke_run, *_variant(smoke_run, "ngf.grid_points", 1001))
    assert {"ngf_fit", "ngf_predict"} <= set(jobs)
    assert not {"model_fit", "model_predict"} & set(jobs)
    assert not UPSTREAM & set(jobs)


def test_html_report_builds(smoke_run):
    res = run_snakemake(smoke_run, *SMOKE, "--report", "results/report.html")
    html = (smoke_run / "results" / "report.html").read_text(errors="replace")
    assert len(html) > 50_000
    assert "fig05_velocity" in html and "summary.csv" in html
    # no docutils error in any caption or the workflow page (e.g. a bare |x| substitution)
    for marker in ("system-message", "System Message", "Docutils System Messages"):
        assert marker not in html, marker
    log = res.stdout + res.stderr
    for level in ("(WARNING/2)", "(ERROR/3)", "(SEVERE/4)"):
        assert level not in log, log[-3000:]
    # the workflow-level page and each figure's own caption
    assert "What the pipeline does" in html and "The claims table" in html
    assert "Compare with the paper" in html and "Figs. 8 and 14" in html


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
BROWSER_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--hide-scrollbars")


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine (.ci/run installs "
                    "Debian's chromium; apt-get install chromium)")
def test_html_report_renders_in_a_real_browser(smoke_run, tmp_path):
    """The report is a JavaScript page: what a reader sees is the DOM after its scripts ran.
    Every figure of the smoke run and the claims table must be listed there, with no
    script error page."""
    report = smoke_run / "results" / "report.html"
    if not report.exists():
        run_snakemake(smoke_run, *SMOKE, "--report", "results/report.html")
    profile = tmp_path / "chromium"
    base = [CHROMIUM, *BROWSER_FLAGS, f"--user-data-dir={profile}",
            "--virtual-time-budget=15000"]
    dom = subprocess.run([*base, "--dump-dom", report.as_uri()], capture_output=True,
                         text=True, timeout=180).stdout
    assert "<body" in dom and len(dom) > 20_000, dom[:2000]
    for name in ("Figures", "fig05_velocity", "fig06_beta", "fig_column", "summary.csv"):
        assert name in dom, f"{name} not rendered in the report"
    shot = tmp_path / "landing.png"
    subprocess.run([*base, "--window-size=1280,900", f"--screenshot={shot}", report.as_uri()],
                   capture_output=True, timeout=180)
    assert shot.exists() and shot.stat().st_size > 10_000


def _jobs_after_a_code_change(smoke_run, module: str, line: str) -> dict:
    """The dry run's jobs with `line` appended to package module `module` (then restored)."""
    src = smoke_run / "workflow" / "chuteflow" / module
    original = src.read_text()
    try:
        src.write_text(original + f"\n{line}\n")
        return dry_run_jobs(smoke_run, *SMOKE)
    finally:
        src.write_text(original)


def test_stage_code_change_reruns_that_stage_and_downstream(smoke_run):
    jobs = _jobs_after_a_code_change(smoke_run, "fit/fits.py", "_A_CHANGE_TO_THE_FIT_STAGE = 1")
    assert "fit_scene" in jobs
    assert not UPSTREAM & set(jobs)


def test_a_claims_code_change_reruns_the_claims_table_and_no_figure(smoke_run):
    jobs = _jobs_after_a_code_change(smoke_run, "claims/checks.py", "_A_CHANGE_TO_A_CLAIM = 1")
    assert set(jobs) == {"claims"}, jobs


def test_prose_edits_in_the_dem_engine_rerun_nothing(smoke_run):
    """The code hash is taken over the syntax tree without docstrings: fixing a docstring
    or a comment in the pymunk engine (engines/pymunk/chute.py) must not rerun a single DEM run."""
    src = smoke_run / "workflow" / "chuteflow" / "engines" / "pymunk" / "chute.py"
    original = src.read_text()
    edited = original.replace('"""The Chute: grains between', '"""The Chute (docstring edited): grains between',
                              1).replace("# --- checkpoints", "# --- checkpoints (edited)", 1)
    assert edited != original
    try:
        src.write_text(edited)
        jobs = dry_run_jobs(smoke_run, *SMOKE)
    finally:
        src.write_text(original)
    assert not jobs, jobs


def test_beta_checks_table_and_tracked_copies(smoke_run, tmp_path):
    from chuteflow.fit import beta_checks
    out = tmp_path / "study"
    text = beta_checks.run(smoke_run / "results", str(out))
    rows = [line for line in text.splitlines() if line.startswith(("| 8 ", "| 10 "))]
    assert len(rows) == 2  # the smoke widths, each with beta, shape-free widths, balance
    assert (out / "checks.md").read_text() == text
    assert (out / "fits" / "beta_vs_width.nc").exists()
    assert any((out / "profiles").glob("w8_t0_lid_free.nc"))
    assert not list(out.rglob("runs"))  # never the raw runs
# One file of every stage of the smoke workflow, CF-checked (the tradeoff study's files:
# test_workflow_tradeoff.py).
CF_FILES = ("packings/w8_lid_s1.nc", "runs/w8_t0_lid_free_s1.nc", "profiles/w8_t0_lid_free.nc",
            "fits/w8_t0_lid_free.nc", "fits/beta_vs_width.nc", "model/params.nc",
            "model/predictions.nc", "model/ngf_params.nc", "model/ngf_predictions.nc")


def test_every_unit_parses_and_names_its_scale(smoke_run):
    ncs = sorted((smoke_run / "results").rglob("*.nc"))
    stages = {p.relative_to(smoke_run / "results").parts[0] for p in ncs}
    assert {"packings", "runs", "profiles", "fits", "model"} <= stages
    assert netcdf_checks.units_parse_and_name_their_scale(ncs) > 100  # really labelled


@pytest.mark.parametrize("rel", CF_FILES)
def test_cf_checker_passes_one_file_of_every_stage(smoke_run, rel, tmp_path):
    netcdf_checks.assert_cf_clean(smoke_run / "results" / rel, tmp_path)


def test_the_periodic_smoke_run_goes_through_every_stage(tmp_path):
    """scenes.column: periodic end to end: no packing, its own simulate rule, the profile and
    fit stages unchanged on its run files, and what needs ends skipped with its reason."""
    pytest.importorskip("lammps")
    wd = copy_workflow(tmp_path)
    run_snakemake(wd, "--configfile", "config/smoke.yaml", "config/smoke_periodic.yaml")
    res = wd / "results" / "smoke_periodic"
    assert not (res / "packings").exists()
    for w in (8, 10):
        run = xr.open_dataset(res / f"runs/w{w}_t0_periodic_free_s1.nc", engine=io.ENGINE)
        assert run.attrs["column"] == "periodic" and run.attrs["periodic_length"] == 10
        assert "control_drag_over_weight" in run.attrs
        fit = io.open_dataset(res / f"fits/w{w}_t0_periodic_free.nc", stage="fit")
        assert 0 < float(fit["beta"]) < w / 2
    summary = (res / "summary.csv").read_text()
    assert "not measured: a periodic column has no ends" in summary
    assert (res / "figures" / "fig_column.png").stat().st_size > 1000
