"""The cost of one d of travel in each scene, side by side in one process on one machine
(issue 38, item 5): pymunk's lid scene, LAMMPS' lid scene and LAMMPS' periodic column, at
each width, with the default config's numerics for that width (its time step, contact tier
and plate speed), sampling and recording as a run does.

    python studies/periodic/cost.py [--widths 10 16 28 44] [--travel 2] [--machine NAME]
        [--out studies/periodic/cost.md]

The lid scenes start from a fresh packing of the default's (pack stage, seed 1; its cost is
reported apart); each scene steps `--travel` d after a warm-up of one sample, timed by the
process's CPU clock, so another job on the other core changes the numbers less than the wall
clock would.  The periodic column's compression before its flow is reported apart, as the
packing is.
"""
from __future__ import annotations

import argparse
import io
import sys
import time
from pathlib import Path

from chuteflow import lab
from chuteflow.lab import Scene, scene_params
from chuteflow.lab.benchmarks import SceneRun

ROOT = Path(__file__).resolve().parents[2]


def default_config() -> dict:
    return lab.load_config(ROOT / "config/config.yaml")


def lid_cost(cfg: dict, width: float, engine: str, packing, travel: float) -> dict:
    """CPU seconds per d of plate travel of the lid scene at `width` with `engine`."""
    sim = scene_params({**cfg["simulate"], "engine": engine}, width)
    run = SceneRun(Scene(width, 0.0, 1), packing, cfg["physics"], sim, log=io.StringIO())
    run.prepare()
    n = max(2, int(round(travel / run.setup.schedule.sample_travel)))
    run.rs.k = 1
    run.sample()                                       # warm-up: the first contact lists
    t0 = time.process_time()
    for k in range(2, n + 2):
        run.rs.k = k
        run.sample()
    cpu = time.process_time() - t0
    chute = run.rs.chute
    if hasattr(chute, "close"):
        chute.close()
    d = n * run.setup.schedule.sample_travel
    return {"cpu_per_d": cpu / d, "grains": len(run.setup.radius), "V": sim["plate_speed"]}


def periodic_cost(cfg: dict, width: float, travel: float) -> dict:
    """CPU seconds per d of wall travel of the periodic column at `width` (its recorder
    included), and of its compression before the flow."""
    from chuteflow.lab.benchmarks import (
        LammpsNumerics,
        PeriodicRecorder,
        column_spec,
        periodic_column_run,
    )

    sim = scene_params({**cfg["simulate"], "engine": "lammps"}, width, column="periodic")
    sim = {**sim, "measure_windows": 1, "window_travel": travel,
           "periodic": {**sim["periodic"], "settle_travel": sim["sample_travel"],
                        "servo_travel": sim["sample_travel"]}}
    c = column_spec(Scene(width, 0.0, 1, "free", "periodic"), cfg["physics"], sim)
    num = LammpsNumerics.from_params(sim["lammps"])
    run = periodic_column_run(c, num)
    steps = max(1, int(round(c.sample_travel / (c.plate_speed * num.dt))))
    rec = PeriodicRecorder(run, steps * c.plate_speed * num.dt, steps * num.dt)
    marks = {}

    def start():
        rec.start()
        marks["flow"] = time.process_time()

    def sample(i, window):
        rec(i, window)
        if i == 0:
            marks["timed"] = time.process_time()          # after a warm-up sample

    t0 = time.process_time()
    try:
        run.run(on_sample=sample, on_start=start)
    finally:
        run.close()
    cpu = time.process_time() - marks["timed"]
    d = (len(rec.diag["travel"]) - 1) * rec.ds
    return {"cpu_per_d": cpu / d, "grains": run.n, "V": c.plate_speed, "L": c.length,
            "compress_cpu": marks["flow"] - t0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--widths", nargs="*", type=float, default=[10, 16, 28, 44])
    ap.add_argument("--travel", type=float, default=2.0)
    ap.add_argument("--machine", default="this machine")
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "cost.md")
    a = ap.parse_args(argv)
    cfg = default_config()
    rows = []
    for w in a.widths:
        t0 = time.process_time()
        packing = lab.make_packing(Scene(w, 0.0, 1), cfg["pack"], cfg["physics"],
                                    log=io.StringIO())
        pack_cpu = time.process_time() - t0
        py = lid_cost(cfg, w, "pymunk", packing, a.travel)
        lm = lid_cost(cfg, w, "lammps", packing, a.travel)
        pe = periodic_cost(cfg, w, a.travel)
        rows.append((w, py, lm, pe, pack_cpu))
        print(f"2b = {w:g}: pymunk lid {py['cpu_per_d']:.2f}, LAMMPS lid {lm['cpu_per_d']:.2f}, "
              f"LAMMPS periodic {pe['cpu_per_d']:.2f} CPU-s per d", flush=True)
    write(rows, a)
    return 0


def write(rows, a) -> None:
    lines = [
        "# The cost of a d of travel, side by side",
        "",
        (f"`python studies/periodic/cost.py --travel {a.travel:g}` on {a.machine}: CPU seconds "
         "per d of plate (or wall) travel, each scene stepping "
        f"{a.travel:g} d after one warm-up sample, sampling and recording as a run does, with "
        "the default config's numerics for its width (pymunk dt 0.02, 0.01 from 2b = 40; LAMMPS "
        "kn and dt by simulate.lammps_wide; V = 0.05, 0.1 from 2b = 40). Grains: the lid "
        "column's (band + 2 x 2 x 2b margins) or the period's (L = max(2b, 20)). What a run "
        "needs besides stepping is apart: the lid scenes' packing (pymunk, shared by both "
         "engines) and the periodic cell's compression."),
        "",
        ("| 2b | grains lid / periodic | pymunk lid | LAMMPS lid | LAMMPS periodic | "
         "periodic / LAMMPS lid (the geometry) | periodic / pymunk lid | packing CPU-s | "
         "compression CPU-s |"),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for w, py, lm, pe, pack_cpu in rows:
        lines.append(
            f"| {w:g} | {py['grains']} / {pe['grains']} | {py['cpu_per_d']:.2f} | "
            f"{lm['cpu_per_d']:.2f} | {pe['cpu_per_d']:.2f} | "
            f"{pe['cpu_per_d'] / lm['cpu_per_d']:.2f} | {pe['cpu_per_d'] / py['cpu_per_d']:.2f} | "
            f"{pack_cpu:.0f} | {pe['compress_cpu']:.0f} |")
    lines += ["", ("A run's DEM cost is about this times its travel (60 d in the periodic "
                   "column: 20 d of settling and 4 windows of 10 d; 50-70 d in the lid scene from "
                   "its steady onset), plus the packing or the compression."), ""]
    a.out.write_text("\n".join(lines))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    sys.exit(main())
