"""A committed study's post-fit stages as a workflow target (studies/<study>/post/)."""
import shutil

import pytest
from chuteflow.stages import reanalyse
from conftest import ROOT, copy_workflow, dry_run_jobs, run_snakemake


@pytest.fixture(scope="module")
def widths_copy(tmp_path_factory):
    """The workflow and the widths campaign's committed profiles, fits and manifest."""
    d = copy_workflow(tmp_path_factory.mktemp("reanalyse"))
    for sub in ("profiles", "fits"):
        shutil.copytree(ROOT / "studies/widths" / sub, d / "studies/widths" / sub)
    for f in ("study.yaml", "overlay.yaml"):
        shutil.copy2(ROOT / "studies/widths" / f, d / "studies/widths" / f)
    return d


def test_the_reanalysis_target_reproduces_the_committed_claims(widths_copy):
    d = widths_copy
    assert dry_run_jobs(d, "studies/widths/post/summary.csv") == {"reanalyse_study": 1}
    run_snakemake(d, "studies/widths/post/summary.csv", timeout=600)
    post = d / "studies/widths/post"
    # the claims table from the committed profiles is the committed one (same code)
    assert (post / "summary.csv").read_text() == (ROOT / "studies/widths/post/summary.csv").read_text()
    assert (post / "model/params.nc").exists() and (post / "model/dtau_laws.nc").exists()
    assert {p.name for p in (post / "figures").glob("*.png")} >= {"fig05_velocity.png",
                                                                 "fig06_beta.png"}
    assert dry_run_jobs(d, "studies/widths/post/summary.csv") == {}
    # a changed profile (Snakemake compares contents, not only times) reruns the reanalysis
    prof = d / "studies/widths/profiles/w10_t0_lid_free.nc"
    prof.write_bytes(prof.read_bytes() + b"\0")
    assert dry_run_jobs(d, "studies/widths/post/summary.csv") == {"reanalyse_study": 1}


def test_a_study_without_profiles_is_refused_naming_the_folder(tmp_path):
    (tmp_path / "empty" / "profiles").mkdir(parents=True)
    with pytest.raises(FileNotFoundError, match=r"empty/profiles: no profiles"):
        reanalyse.study_post(tmp_path / "empty", tmp_path / "staging", ["config/config.yaml"])
    assert not (tmp_path / "empty" / "post").exists()     # nothing half-written


def test_a_manifest_without_configfiles_is_refused(widths_copy, tmp_path):
    d = copy_workflow(tmp_path / "wf")
    shutil.copytree(widths_copy / "studies/widths/profiles", d / "studies/bad/profiles")
    shutil.copytree(widths_copy / "studies/widths/fits", d / "studies/bad/fits")
    (d / "studies/bad/study.yaml").write_text("# no configfiles\n")
    res = run_snakemake(d, "-n", "studies/bad/post/summary.csv", check=False)
    assert res.returncode != 0
    assert "studies/bad/study.yaml: expected `configfiles" in res.stdout + res.stderr


def test_a_study_one_level_down_is_a_target(widths_copy, tmp_path):
    """studies/<engine>/<study>/ (as studies/lammps/preset) is reanalysed like a top one."""
    d = copy_workflow(tmp_path / "wf")
    for sub in ("profiles", "fits"):
        shutil.copytree(widths_copy / "studies/widths" / sub, d / "studies/eng/nested" / sub)
    shutil.copy2(widths_copy / "studies/widths/study.yaml", d / "studies/eng/nested/study.yaml")
    assert dry_run_jobs(d, "studies/eng/nested/post/summary.csv") == {"reanalyse_study": 1}


def test_refit_changes_only_the_fit_setting_asked_for(tmp_path):
    """`python -m chuteflow refit STUDY --set weighting=...`: a study's fits redone from its
    own profiles with one fit setting changed.  Refitting with the weighting a file already
    records beside its own (beta_<weighting>) gives that beta, and the file says so."""
    from chuteflow.__main__ import main
    from chuteflow.core.io import open_dataset

    study = tmp_path / "study"
    for sub in ("profiles", "fits"):
        (study / sub).mkdir(parents=True)
        shutil.copy(ROOT / "studies/margins" / sub / "w10_t0_lid_free.nc", study / sub)
    before = open_dataset(study / "fits/w10_t0_lid_free.nc")
    other = "floored" if before.attrs["weighting"] != "floored" else "none"
    expected = float(before[f"beta_{other}"])
    before.close()
    assert main(["refit", str(study), "--set", f"weighting={other}"]) == 0
    after = open_dataset(study / "fits/w10_t0_lid_free.nc")
    assert after.attrs["weighting"] == other
    # the committed file was fitted on another machine: its rounding differs in the 9th digit
    assert float(after["beta"]) == pytest.approx(expected, rel=1e-6)
    # a mistyped setting is refused before anything is written, naming the key
    with pytest.raises(KeyError, match="fit.weighing"):
        reanalyse.refit(study, {"weighing": "none"})
    # a study folder whose fit has no profile beside it is refused, naming the file
    (study / "profiles/w10_t0_lid_free.nc").unlink()
    with pytest.raises(FileNotFoundError, match="w10_t0_lid_free.nc"):
        reanalyse.refit(study, {})
    assert main(["refit", str(study), "--set", "weighting"]) == 2


def test_a_reanalysis_takes_todays_post_fit_sections_whatever_git_can_show():
    """The runs' commit supplies what made the runs (scenes, physics, simulate, profile,
    fit); the stages a reanalysis reruns take today's sections, so the target gives the
    same claims in a clone with history and in a copy without it."""
    files = [ROOT / "config/config.yaml", ROOT / "config/widths.yaml"]
    today = reanalyse.merged_config(files)
    then = reanalyse.merged_config(files, commit="9f1b8a4")
    for section in reanalyse.POST_SECTIONS:
        assert then[section] == today[section]
    assert then["scenes"] == today["scenes"]
