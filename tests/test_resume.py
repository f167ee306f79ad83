"""A DEM run killed with SIGKILL resumes from its last window-end checkpoint."""
import io
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
from chuteflow import simulate
from chuteflow.core.io import open_dataset, provenance, write_dataset
from chuteflow.core.scene import Scene
from chuteflow.simulate import pack

SCENE = "w8_t0_lid_free_s1"


@pytest.fixture(scope="module")
def setup(tmp_path_factory, smoke_config):
    d = tmp_path_factory.mktemp("resume")
    sc = Scene.parse(SCENE)
    pk = pack.make_packing(Scene(sc.width, 0, sc.seed, column=sc.column), smoke_config["pack"],
                           smoke_config["physics"])
    pk.attrs.update(provenance("pack", {"pack": smoke_config["pack"]}, 0.0))
    write_dataset(pk, d / "packing.nc")
    cfg = {"physics": smoke_config["physics"],
           # longer than the smoke run, so that there is a middle to kill it in
           "simulate": {**smoke_config["simulate"], "measure_windows": 8, "max_travel": 80.0,
                        "progress_seconds": 0.5}}
    (d / "cfg.json").write_text(json.dumps(cfg))
    with open(os.devnull, "w") as quiet:
        reference = simulate.run_scene(sc, pk, cfg["physics"], cfg["simulate"], quiet)
    return d, cfg, reference


def launch(d, out):
    code = ("import json, sys; from chuteflow import simulate; "
            f"simulate.run({SCENE!r}, {str(d / 'packing.nc')!r}, "
            f"json.load(open({str(d / 'cfg.json')!r})), {str(out)!r})")
    return subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)


def test_sigkill_mid_run_resumes_from_the_last_window(setup):
    d, cfg, reference = setup
    out = d / f"{SCENE}.nc"
    ckpt = simulate.Checkpoint.for_output(out, SCENE).path  # same hidden name as the run's
    proc = launch(d, out)
    t0 = time.time()
    while not ckpt.exists() and time.time() - t0 < 120:
        time.sleep(0.02)
    time.sleep(0.3)  # well inside a later window
    assert proc.poll() is None, "the run ended before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert ckpt.exists() and not out.exists()
    saved = simulate.Checkpoint(ckpt, "").path.stat().st_size
    assert saved > 0
    # rerun: it resumes instead of starting again, and completes
    proc = launch(d, out)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err[-2000:]
    assert "resuming from its checkpoint" in err
    assert out.exists() and not ckpt.exists(), "a finished run keeps no checkpoint"
    assert not list(d.glob(".*tmp*")), "half-written files left behind"
    run = xr.load_dataset(out)
    # the windows finished before the kill are the uninterrupted run's, bit for bit
    n_before = int(err.split("(")[1].split(" windows done")[0]) if "windows done" in err else 0
    assert n_before >= 1
    np.testing.assert_array_equal(run["window_flux"].values[:n_before],
                                  reference["window_flux"].values[:n_before])
    # after it, Chipmunk's rebuilt contact graph makes the continuation statistically
    # equivalent only: same steady state, flux condition and measured windows
    assert run.attrs["steady"] == 1 and reference.attrs["steady"] == 1
    meas = run["window_steady"].values == 1
    assert meas.sum() == cfg["simulate"]["measure_windows"]
    assert abs(run["window_flux"].values[meas].mean() - 1) < 0.05
    assert run["x"].size > 0 and run["fx"].size > 0


def test_a_checkpoint_from_other_settings_is_never_used(setup, tmp_path):
    out = tmp_path / f"{SCENE}.nc"
    a = simulate.Checkpoint.for_output(out, SCENE, {"dt": 0.01})
    b = simulate.Checkpoint.for_output(out, SCENE, {"dt": 0.02})
    assert a.path == b.path and a.fingerprint != b.fingerprint
    a.save({"anything": 1})
    with open(os.devnull, "w") as quiet:
        assert b.load(quiet) is None and not b.path.exists()
        a.path.write_bytes(b"\x80garbage")
        assert a.load(quiet) is None and not a.path.exists()


def test_a_checkpoint_from_other_code_is_discarded(setup, tmp_path, monkeypatch):
    d, cfg, _ = setup
    out = tmp_path / f"{SCENE}.nc"
    packing = open_dataset(d / "packing.nc")
    old = simulate.checkpoint_for(out, Scene.parse(SCENE), cfg, packing)
    old.save({"state of": "the old code"})
    monkeypatch.setattr(simulate.checkpoint, "code_version", lambda stage, engine="pymunk": "edited-code")
    new = simulate.checkpoint_for(out, Scene.parse(SCENE), cfg, packing)
    assert new.path == old.path and new.fingerprint != old.fingerprint
    log = io.StringIO()
    assert new.load(log) is None and not new.path.exists()
    assert "written with other settings" in log.getvalue()
