"""The smoke workflow through a real single-node SLURM cluster equals a local run."""
import os

import numpy as np
import pytest
import slurm_cluster
from chuteflow import io
from conftest import copy_workflow, dry_run_jobs, run_snakemake

pytestmark = [pytest.mark.workflow, pytest.mark.slurm]
TARGET = ("results/model/predictions.nc",)
SMOKE = ("--configfile", "config/smoke.yaml")


def test_slurm_profile_dry_run_lists_the_jobs(tmp_path):
    wd = copy_workflow(tmp_path)
    jobs = dry_run_jobs(wd, *TARGET, "--profile", "config/profiles/slurm", *SMOKE)
    assert {"pack", "simulate", "profile", "model_fit", "model_predict"} <= set(jobs)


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
    local = copy_workflow(tmp_path / "local")
    run_snakemake(local, *TARGET, *SMOKE)
    remote = copy_workflow(tmp_path / "slurm")
    run_snakemake(remote, *TARGET, "--profile", "config/profiles/slurm", "--jobs", "2", *SMOKE,
                  timeout=1200)
    nc = sorted(p.relative_to(local) for p in (local / "results").rglob("*.nc"))
    assert nc, "local run produced nothing"
    for rel in nc:
        a = io.open_dataset(local / rel)
        b = io.open_dataset(remote / rel)
        assert set(a.data_vars) == set(b.data_vars), rel
        for v in a.data_vars:
            np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=f"{rel}:{v}")
