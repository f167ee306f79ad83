"""A DEM job killed with SIGKILL reruns and completes; finished outputs are untouched."""
import hashlib
import os
import signal
import subprocess
import time

import pytest
from conftest import copy_workflow, run_snakemake, snakemake_bin

pytestmark = pytest.mark.workflow


def _sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_sigkill_mid_run_then_rerun(tmp_path):
    wd = copy_workflow(tmp_path)
    cfg = (wd / "config" / "smoke.yaml").read_text()
    # Longer DEM runs so that one is surely caught mid-way.
    slow = cfg.replace("min_travel: 4.0", "min_travel: 12.0").replace("max_travel: 30.0",
                                                                       "max_travel: 60.0")
    (wd / "config" / "slow.yaml").write_text(slow)
    # Two DEM runs, one after the other on one core: what a crash mid-run can touch (the
    # later stages write atomically too, tested in test_io).
    args = ["results/runs/w8_t0_lid_free_s1.nc", "results/runs/w10_t0_lid_free_s1.nc",
            "--configfile", "config/slow.yaml"]
    proc = subprocess.Popen([snakemake_bin(), "--cores", "1", *args], cwd=wd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    runs = wd / "results" / "runs"
    deadline = time.time() + 300
    victim = None
    try:
        while time.time() < deadline and victim is None:
            done = list(runs.glob("*.nc")) if runs.exists() else []
            logs = list((wd / "results/logs/simulate").glob("*.log")) \
                if (wd / "results/logs/simulate").exists() else []
            running = [f for f in logs if not (runs / (f.stem + ".nc")).exists()
                       and "travel" in f.read_text()]
            if done and running:
                victim = running[0].stem
                break
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)   # the whole job tree, as a crash would
        proc.wait()
    assert victim, "never caught a DEM job running after another had finished"
    # Hidden ".name.tmpPID.nc" files are writes the kill interrupted (swept by the rerun),
    # not finished outputs.
    finished = {p: _sha(p) for p in (wd / "results").rglob("*.nc")
                if not p.name.startswith(".")}
    assert not (runs / f"{victim}.nc").exists()
    # A killed Snakemake leaves its lock: the documented recovery is --unlock, then rerun.
    run_snakemake(wd, "--unlock", *args)
    run_snakemake(wd, *args, "--rerun-incomplete")
    assert (runs / f"{victim}.nc").exists()
    for p, h in finished.items():
        assert _sha(p) == h, f"{p} was rewritten"
    assert not list((wd / "results").rglob(".*tmp*")), "half-written files left behind"
