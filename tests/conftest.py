import copy
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def smoke_config():
    """The smoke preset as Snakemake sees it: its overlay merged over config/config.yaml."""
    from chuteflow.core.config import merge

    return merge(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()),
                 yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text()))


@pytest.fixture
def cfg(smoke_config):
    return copy.deepcopy(smoke_config)


def snakemake_bin():
    exe = Path(sys.executable).with_name("snakemake")
    return str(exe) if exe.exists() else "snakemake"


def copy_workflow(dest: Path) -> Path:
    """A minimal copy of the workflow (no results) to run Snakemake in isolation."""
    dest.mkdir(parents=True, exist_ok=True)
    for item in ("Snakefile", "workflow", "config", "data"):
        src = ROOT / item
        if src.is_dir():
            shutil.copytree(src, dest / item, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / item)
    # the committed study file the default config's fit stage reads (fit.seed_variance)
    var = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["fit"]["seed_variance"]
    if var:
        (dest / var).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / var, dest / var)
    return dest


def run_snakemake(workdir: Path, *args, check=True, timeout=900):
    cmd = [snakemake_bin(), "--cores", "2", *args]
    res = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout)
    if check and res.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{res.stdout[-3000:]}\n{res.stderr[-5000:]}")
    return res


def dry_run_jobs(workdir: Path, *args) -> dict:
    """Rule -> job count from `snakemake -n` (the 'Job stats' table)."""
    res = run_snakemake(workdir, "-n", *args)
    out = res.stdout + res.stderr
    jobs = {}
    if "Nothing to be done" in out:
        return jobs
    lines = out.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip().startswith("Job stats"))
    except StopIteration:
        return jobs
    for line in lines[start + 3:]:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit():
            break
        if parts[0] not in ("total", "all"):
            jobs[parts[0]] = int(parts[1])
    return jobs


def dry_run_outputs(workdir: Path, *args) -> set[str]:
    """Every output file of the jobs `snakemake -n` would run."""
    res = run_snakemake(workdir, "-n", *args)
    outs = set()
    for line in (res.stdout + res.stderr).splitlines():
        if line.strip().startswith("output:"):
            outs |= {f.strip() for f in line.split(":", 1)[1].split(",")}
    return outs


def assert_same_run_contract(a, b, names) -> None:
    """Two run files with the same variables, coordinates and attributes (names: which of
    b's variables to compare dims, dtypes and attributes of)."""
    assert set(a.data_vars) == set(b.data_vars)
    assert set(a.coords) == set(b.coords)
    for name in names:
        assert a[name].dims == b[name].dims, name
        assert a[name].dtype == b[name].dtype, name
        assert set(a[name].attrs) == set(b[name].attrs), name
    assert set(a.attrs) == set(b.attrs)


# The slowest test files first (measured with --durations=0): pytest-xdist hands whole files
# to workers in collection order (--dist loadfile), so the long ones must not start last.
SLOW_FIRST = ("test_workflow.py", "test_slurm.py", "test_workflow_tradeoff.py", "test_fits.py",
              "test_lammps_mpi.py", "test_reanalyse.py", "test_config.py", "test_crash.py",
              "test_dem.py")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}
    # stable: the tests of one file keep their order (some build on the one before)
    items.sort(key=lambda item: rank.get(item.path.name, len(SLOW_FIRST)))


def require_lammps_wheel() -> None:
    """Skip the calling test module where the LAMMPS wheel cannot load, but never on CI (it
    installs the pin) and never on an error of ours: importing chuteflow.engines.lammps fails."""
    from chuteflow.engines import lammps as dem_lammps

    try:
        dem_lammps.load()
    except dem_lammps.LammpsUnavailable as exc:
        if os.environ.get("CI"):
            raise
        pytest.skip(f"LAMMPS wheel cannot be loaded: {exc}", allow_module_level=True)
