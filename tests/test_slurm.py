"""The smoke workflow through a real single-node SLURM cluster equals a local run."""
import os
import re
import subprocess

import numpy as np
import pytest
import slurm_cluster
import yaml
from chuteflow.core import io
from conftest import ROOT, copy_workflow, dry_run_jobs, run_snakemake, snakemake_bin

pytestmark = [pytest.mark.workflow, pytest.mark.slurm]
TARGET = ("results/model/predictions.nc",)
SMOKE = ("--configfile", "config/smoke.yaml")
SCENE = ("results/fits/w8_t0_lid_free.nc",)
# The test cluster has no accounting (so squeue, not sacct) and jobs of seconds: these are
# its values (status every second, not every 10 s), not the profile's (a site's are in config/profiles/slurm/config.yaml).
CI_TIMINGS = ("--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks", "2",
              "--seconds-between-status-checks", "1")
PROFILE = ROOT / "config" / "profiles" / "slurm" / "config.yaml"


def test_slurm_profile_dry_run_lists_the_jobs(tmp_path):
    wd = copy_workflow(tmp_path)
    jobs = dry_run_jobs(wd, *TARGET, "--profile", "config/profiles/slurm", *SMOKE)
    assert {"pack", "simulate", "profile", "model_fit", "model_predict"} <= set(jobs)


def test_profile_holds_no_resources_and_no_site_values():
    text = PROFILE.read_text()
    prof = yaml.safe_load(text)
    assert prof["executor"] == "slurm"
    for key in ("default-resources", "set-resources", "slurm-init-seconds-before-status-checks",
                "slurm-status-command"):
        assert key not in prof, key
    assert "slurm_partition=" in text and "slurm_account=" in text  # documented for the user


def _job_blocks(out: str) -> dict[str, tuple[str, str]]:
    """Rule name -> ("rule" or "localrule", the first job's block) from Snakemake's job log."""
    blocks = {}
    for m in re.finditer(r"^(localrule|rule) (\w+):\n((?:    .*\n)*)", out, re.MULTILINE):
        blocks.setdefault(m.group(2), (m.group(1), m.group(3)))
    return blocks


def test_cluster_rules_carry_their_resources(tmp_path):
    wd = copy_workflow(tmp_path)
    res = run_snakemake(wd, "-n", "--profile", "config/profiles/slurm", *SMOKE)
    blocks = _job_blocks(res.stdout + res.stderr)
    for rule in ("pack", "simulate", "profile"):
        block = blocks[rule][1]
        assert re.search(r"mem_mb=\d+", block) and re.search(r"runtime=\d+", block), block
    # the rule's own values (workflow/rules/simulate.smk), first attempt
    assert "runtime=30" in blocks["simulate"][1] and "mem_mb=1000" in blocks["simulate"][1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    why = slurm_cluster.available()
    if why:
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the SLURM test: {why}")
        pytest.skip(why)
    info = slurm_cluster.start(tmp_path_factory.mktemp("slurm"))
    yield info
    slurm_cluster.stop(info)


def test_smoke_on_slurm_equals_local(cluster, tmp_path):
    """One smoke scene through SLURM: its pack, simulate and profile jobs are cluster jobs,
    its fit a job of the submitting host (a localrule, as every stage after it), and every
    file equals a local run's."""
    local = copy_workflow(tmp_path / "local")
    remote = copy_workflow(tmp_path / "slurm")
    # the local run beside the cluster run: the latter mostly waits for status checks
    with subprocess.Popen([snakemake_bin(), "--cores", "1", *SCENE, *SMOKE], cwd=local,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as here:
        res = run_snakemake(remote, *SCENE, "--profile", "config/profiles/slurm", "--jobs",
                            "2", *SMOKE, *CI_TIMINGS, timeout=1200)
        log = here.communicate(timeout=600)[0]
    assert here.returncode == 0, log[-3000:]
    blocks = _job_blocks(res.stdout + res.stderr)
    for rule in ("pack", "simulate", "profile"):
        assert blocks[rule][0] == "rule", rule              # a cluster job, not a localrule
    assert blocks["fit_scene"][0] == "localrule"
    assert "has been submitted with SLURM jobid" in res.stdout + res.stderr
    nc = sorted(p.relative_to(local) for p in (local / "results").rglob("*.nc"))
    assert len(nc) == 4, nc                                 # packing, run, profile, fit
    for rel in nc:
        a = io.open_dataset(local / rel)
        b = io.open_dataset(remote / rel)
        assert set(a.data_vars) == set(b.data_vars), rel
        for v in a.data_vars:
            np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=f"{rel}:{v}")
