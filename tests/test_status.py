"""`python -m chuteflow status`: done, running, stopped and failed runs from their logs."""
import os
import time

from chuteflow.__main__ import main
from chuteflow.pipeline.status import collect, table

LINE = ("[simulate {s}] travel  33.75/60.0 d ( 56.2%), flux 1.030, steady yes @20.0 d, "
        "230 steps/s (310,500 grain-steps/s), ~228 s left\n")


def _results(tmp_path):
    res = tmp_path / "results" / "mine"
    (res / "logs" / "simulate").mkdir(parents=True)
    (res / "runs").mkdir()
    logs = {}
    for scene in ("w16_t0_lid_free_s1", "w16_t0_lid_free_s2", "w16_t0_lid_free_s3",
                  "w16_t0_lid_free_s4"):
        logs[scene] = res / "logs" / "simulate" / f"{scene}.log"
        logs[scene].write_text(LINE.format(s=scene))
    (res / "runs" / "w16_t0_lid_free_s1.nc").write_bytes(b"")          # done
    old = time.time() - 3600
    os.utime(logs["w16_t0_lid_free_s3"], (old, old))                    # stopped
    with open(logs["w16_t0_lid_free_s4"], "a") as fh:                   # failed
        fh.write("chuteflow.engines.pymunk.params.DEMError: grain overlap 0.05 exceeds the guard\n")
    return tmp_path / "results"


def test_status_tells_done_running_stopped_and_failed_apart(tmp_path):
    rows = {r.scene: r for r in collect([_results(tmp_path)])}
    assert rows["w16_t0_lid_free_s1"].state == "done"
    run = rows["w16_t0_lid_free_s2"]
    assert run.state == "running" and run.percent == 56.2 and run.left_seconds == 228
    assert rows["w16_t0_lid_free_s3"].state == "stopped"
    assert rows["w16_t0_lid_free_s4"].state == "failed"
    assert "exceeds the guard" in rows["w16_t0_lid_free_s4"].message
    text = table(list(rows.values()))
    assert "1 done, 1 failed, 1 running, 1 stopped" in text and "3m48s" in text


def test_status_command_refuses_a_missing_folder(tmp_path, capsys):
    assert main(["status", str(tmp_path / "nowhere")]) == 2
    assert "no such results folder" in capsys.readouterr().err
    assert main(["status", str(_results(tmp_path))]) == 0
    assert "w16_t0_lid_free_s2 | running" in capsys.readouterr().out
