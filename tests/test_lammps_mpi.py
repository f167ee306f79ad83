"""One LAMMPS run over 2 MPI ranks (simulate.lammps.ranks: 2): the same chute as on one rank
up to round-off, Newton grain by grain, the run file of a one-rank run, and the Snakemake
job of that many cores (and SLURM tasks).  Tiny scene (2b = 8, 112 grains); skipped, with
the reason, where mpi4py or MPICH's mpiexec cannot start 2 ranks."""
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from chuteflow import simulate
from chuteflow.core.io import open_dataset, provenance, write_dataset
from chuteflow.core.scene import Scene
from chuteflow.pipeline.resources import mpi_launcher
from chuteflow.simulate import pack
from conftest import ROOT, assert_same_run_contract, copy_workflow, require_lammps_wheel, run_snakemake

require_lammps_wheel()

from lammps_mpi_chute import STEPS, flowing_chute  # noqa: E402  (it loads LAMMPS)

SCENE = "w8_t0_lid_free_s1"   # the smoke config's smallest lid scene
RANKS = 2
HERE = Path(__file__).resolve().parent
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(
    p for p in (str(ROOT / "workflow"), str(HERE), os.environ.get("PYTHONPATH")) if p)}


def _mpiexec(*args, timeout=300):
    cmd = [mpi_launcher(), "-n", str(RANKS), sys.executable, *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=ENV,
                          stdin=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def mpi():
    """Skip unless mpi4py loads and mpiexec starts 2 ranks that see each other."""
    try:
        import mpi4py  # noqa: F401
    except ImportError as exc:
        pytest.skip(f"mpi4py cannot be imported (pinned in environment.txt): {exc}")
    try:
        # rank 0 alone prints (two ranks' prints into one pipe interleave)
        res = _mpiexec("-c", "from mpi4py import MPI; c = MPI.COMM_WORLD; n = c.allreduce(1); "
                       "c.rank or print(n)", timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        pytest.skip(f"{mpi_launcher()} cannot start {RANKS} ranks: {exc}")
    if res.returncode != 0 or res.stdout.split() != [str(RANKS)]:
        pytest.skip(f"{mpi_launcher()} -n {RANKS} with mpi4py does not work here "
                    f"(exit {res.returncode}): {res.stdout[-300:]!r} {res.stderr[-500:]}")


@pytest.fixture(scope="module")
def packing_file(smoke_config, tmp_path_factory):
    sc = Scene.parse(SCENE)
    pk = pack.make_packing(Scene(sc.width, 0, sc.seed, column=sc.column), smoke_config["pack"],
                           smoke_config["physics"], log=io.StringIO())
    pk.attrs.update(provenance("pack", {"pack": smoke_config["pack"]}, 0.0))
    path = tmp_path_factory.mktemp("pack") / "w8_lid_s1.nc"
    write_dataset(pk, path)
    return path


@pytest.fixture(scope="module")
def chute_on_ranks(mpi, smoke_config, packing_file, tmp_path_factory):
    d = tmp_path_factory.mktemp("chute")
    params = d / "lammps.json"
    params.write_text(json.dumps({**smoke_config["simulate"]["lammps"], "ranks": RANKS}))
    out = d / "chute.npz"
    res = _mpiexec(str(HERE / "lammps_mpi_chute.py"), str(packing_file), str(params), str(out),
                   str(d / "chute.checkpoint"))
    assert res.returncode == 0, res.stderr[-3000:]
    return dict(np.load(out))


def test_the_ranks_split_the_channel_and_hold_the_same_whole_arrays(chute_on_ranks):
    got = chute_on_ranks
    assert int(got["ranks"]) == RANKS
    # processors 1 * 1: slabs side by side across the channel (y), none along the column
    assert list(got["procgrid"]) == [1, RANKS, 1]
    owned = got["owned"]
    assert owned.sum() == 112 and owned.min() > 20   # every grain on exactly one rank
    assert bool(got["same"])   # state, contacts and forces gathered alike on every rank
    assert len(got["st_x"]) == 112 and np.all(np.isfinite(got["st_x"]))


def test_two_ranks_step_the_one_rank_chute_up_to_round_off(chute_on_ranks, smoke_config,
                                                           packing_file):
    ch = flowing_chute(open_dataset(packing_file), smoke_config["simulate"]["lammps"])
    ch.step(STEPS)
    st, ct = ch.state(), ch.contacts()
    got = chute_on_ranks
    for key in ("x", "y", "vx", "vy", "omega"):
        np.testing.assert_allclose(got[f"st_{key}"], st[key], rtol=0, atol=1e-8, err_msg=key)
    for key in ("a", "partner"):
        np.testing.assert_array_equal(got[f"ct_{key}"], ct[key])
    np.testing.assert_allclose(got["ct_fx"], ct["fx"], rtol=0, atol=1e-6)
    assert float(got["plate"]) == pytest.approx(ch.plate_x, abs=1e-12)
    assert float(got["lid"]) == pytest.approx(ch.lid_x, abs=1e-8)
    ch.close()


def test_exported_contact_forces_are_the_applied_ones_on_two_ranks(chute_on_ranks):
    """tests/test_lammps.py's Newton check on the gathered arrays: contacts listed on
    either rank (pairs across the slabs' border included) plus gravity sum to the force
    LAMMPS applied to each grain."""
    got = chute_on_ranks
    a, partner, mass, applied = got["ct_a"], got["ct_partner"], got["mass"], got["applied"]
    grain = partner >= 0
    for k, (key, g) in enumerate((("fx", 1.0), ("fy", 0.0))):
        f = np.bincount(a, weights=got[f"ct_{key}"], minlength=len(mass))
        f -= np.bincount(partner[grain], weights=got[f"ct_{key}"][grain], minlength=len(mass))
        resid = applied[:, k] - (f + mass * g)
        assert np.abs(resid).max() < 1e-9 * max(1.0, np.abs(applied).max()), key


def test_checkpoint_round_trip_on_two_ranks(chute_on_ranks):
    got = chute_on_ranks
    for key in ("x", "y", "vx", "vy", "omega", "angle"):
        np.testing.assert_allclose(got[f"back_{key}"], got[f"st_{key}"], rtol=0, atol=1e-12)
    assert float(got["back_plate"]) == pytest.approx(float(got["plate"]))
    assert float(got["back_lid"]) == pytest.approx(float(got["lid"]))


LAMMPS_SMOKE = """simulate:
  engine: lammps
  steady_flux_tol: 0.1
  steady_profile_tol: 0.3
  steady_loss_tol: 0.15
  lid_servo: {gain: 1.0, balance_tol: 0.25, max_change: 0.5}
"""


@pytest.fixture(scope="module")
def run_files(mpi, tmp_path_factory):
    """The smoke scene's run file on 2 ranks, end to end through Snakemake (pack, then the
    simulate job, which starts `mpiexec -n 2 python -m chuteflow.simulate run`), and on
    one rank from the same packing and settings (the stage's own edge, driver.run)."""
    wd = copy_workflow(tmp_path_factory.mktemp("wf"))
    (wd / "lammps.yaml").write_text(LAMMPS_SMOKE)   # tests/test_lammps.py's tolerances
    (wd / "ranks.yaml").write_text("simulate:\n  lammps: {ranks: 2}\n")
    target = f"results/runs/{SCENE}.nc"
    run_snakemake(wd, target, "--configfile", "config/smoke.yaml", "lammps.yaml", "ranks.yaml")
    log = (wd / f"results/logs/simulate/{SCENE}.log").read_text()
    assert f"mpiexec -n {RANKS} " in log and log.count("] done:") == 1, log  # rank 0 logs
    assert not list((wd / "results/runs").glob(".*"))   # no checkpoint or params left
    two = open_dataset(wd / target)
    cfg = json.loads(two.attrs["params_json"])
    assert cfg["simulate"]["lammps"]["ranks"] == RANKS
    cfg["simulate"]["lammps"]["ranks"] = 1
    one = tmp_path_factory.mktemp("one") / f"{SCENE}.nc"
    simulate.run(SCENE, str(wd / two.attrs["packing"]), cfg, str(one), log=io.StringIO())
    return open_dataset(one), two


def test_two_rank_run_file_has_the_one_rank_contract(run_files):
    one, two = run_files
    assert_same_run_contract(two, one, one.variables)
    assert two.attrs["engine"] == "lammps"
    # grains conserved: all of them in the run, every recorded one finite
    assert two.attrs["n_grains"] == one.attrs["n_grains"] == 112
    assert two.sizes["grain"] == 112
    assert np.all(np.isfinite(two["x"].values)) and np.all(np.isfinite(two["vx"].values))


def test_two_rank_run_flows_like_the_one_rank_run(run_files):
    one, two = run_files
    for ds in run_files:
        meas = ds["window_steady"].values == 1
        assert meas.any()
        assert abs(ds["window_flux"].values[meas].mean() - 1) < 0.1
        assert float(ds["overlap_max"].max()) < 0.03
    # the first samples, before chaos has amplified the ranks' other summation order (the
    # lid's gap grew ~100-fold a sample: 7e-13, 3e-10, 4e-8 d, then 3e-4 d at the fourth)
    n = min(one.sizes["sample"], two.sizes["sample"])
    np.testing.assert_array_equal(two["plate_x"].values[:n], one["plate_x"].values[:n])
    np.testing.assert_allclose(two["lid_x"].values[:3], one["lid_x"].values[:3], atol=1e-5)


def test_simulate_rule_is_a_job_of_ranks_cores_and_slurm_tasks(tmp_path):
    """With ranks 2 the simulate job takes 2 threads and is an MPI job (tasks, mpi,
    cpus_per_task 1), which the SLURM executor submits as --ntasks=2 --cpus-per-task=1;
    at the default (1 rank) the job is the one it was."""
    wd = copy_workflow(tmp_path)
    (wd / "lammps.yaml").write_text("simulate:\n  engine: lammps\n")
    (wd / "ranks.yaml").write_text("simulate:\n  lammps: {ranks: 2}\n")
    target = "results/runs/w8_t0_lid_free_s1.nc"
    smoke = ("--configfile", "config/smoke.yaml", "lammps.yaml")

    def block(*extra):
        out = run_snakemake(wd, "-n", target, *smoke, *extra)
        text = out.stdout + out.stderr
        return text[text.index("rule simulate:"):].split("\n\n")[0]

    serial = block()
    assert "threads:" not in serial and "tasks=" not in serial and "mpi=" not in serial
    assert "mem_mb=1000," in serial
    mpi_job = block("ranks.yaml")
    assert "threads: 2" in mpi_job
    for res in ("tasks=2", f"mpi={mpi_launcher()}", "cpus_per_task=1", "mem_mb=2000"):
        assert res in mpi_job, (res, mpi_job)
    submit = pytest.importorskip("snakemake_executor_plugin_slurm.submit_string")

    class Resources(dict):
        __getattr__ = dict.__getitem__

    job = type("Job", (), {"resources": Resources(runtime=30, mem_mb=2000, tasks=2,
                                                  mpi=mpi_launcher(), cpus_per_task=1),
                           "threads": 2})()
    call = submit.get_submit_command(job, {"run_uuid": "u", "slurm_logfile": "l",
                                           "comment_str": "c", "account": "", "partition": "",
                                           "workdir": "."})
    assert "--ntasks=2" in call and "--cpus-per-task=1" in call
