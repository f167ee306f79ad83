"""Cost of one scene in both engines and over MPI ranks, side by side in one run.

    PYTHONPATH=workflow python studies/lammps/mpi_speed.py PACKING.nc SCENE [--steps N]
        [--repeats R] [--ranks 1 2] [--configfile config/config.yaml ...] [--out FILE.md]

For each engine setting (pymunk; LAMMPS on each number of ranks) the scene's chute is built
from the packing exactly as the simulate stage builds it (`simulate.driver.make_chute` with
the merged config's `scene_params`), warmed up for a tenth of the steps with the plate moving,
then stepped for N steps (pymunk: as much simulated time, at least 3000 steps) with the wall
clock running. The settings alternate R times
(pymunk, 1 rank, 2 ranks, pymunk, ...), so a change in the machine's load reaches all of them
alike; the table gives the median rate of each. Cost per simulated time counts every rank's
core: core-seconds per unit time = ranks / (steps/s x dt).

A LAMMPS rank count above 1 runs this same file under `mpiexec -n N` (the `--worker` mode).
Touches no result file; prints (and with --out writes) markdown.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _chute(packing_path: str, scene_id: str, cfg: dict, engine: str):
    from chuteflow.lab import Scene, open_dataset, scene_params
    from chuteflow.lab.benchmarks import make_chute

    scene = Scene.parse(scene_id)
    sim = scene_params({**cfg["simulate"], "engine": engine}, 2 * scene.half_width,
                       len(cfg["scenes"]["seeds"]), scene.column)
    packing = open_dataset(packing_path, stage="pack", require=("radius", "x", "y"))
    setup, chute, _ = make_chute(scene, packing, cfg["physics"], sim)
    return chute, len(setup.radius)


def measure(packing_path: str, scene_id: str, cfg: dict, engine: str, steps: int) -> dict:
    """Build, warm up (steps // 10), then time `steps` steps of one chute in this process
    (on every rank when run under MPI)."""
    chute, n = _chute(packing_path, scene_id, cfg, engine)
    chute.step(max(steps // 10, 1))
    t0, c0 = time.perf_counter(), time.process_time()
    chute.step(steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    dt = chute.numerics.dt
    if hasattr(chute, "close"):
        chute.close()
    return {"grains": n, "dt": dt, "steps": steps, "wall_s": wall, "cpu_s": cpu}


def _worker(args) -> None:
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    cfg = json.loads(Path(args.worker).read_text())
    cfg["simulate"]["lammps"] = {**cfg["simulate"]["lammps"], "ranks": comm.size}
    rec = measure(args.packing, args.scene, cfg, "lammps", args.steps)
    walls = comm.gather(rec["wall_s"], root=0)
    cpus = comm.gather(rec["cpu_s"], root=0)
    if comm.rank == 0:
        rec.update(wall_s=max(walls), cpu_s=sum(cpus), ranks=comm.size)
        print("RESULT " + json.dumps(rec), flush=True)


def _on_ranks(args, cfg_file: Path, ranks: int) -> dict:
    from chuteflow.lab.benchmarks import mpi_launcher

    cmd = [mpi_launcher(), "-n", str(ranks), sys.executable, __file__, args.packing,
           args.scene, "--steps", str(args.steps), "--worker", str(cfg_file)]
    res = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    line = [s for s in res.stdout.splitlines() if s.startswith("RESULT ")]
    if res.returncode != 0 or not line:
        raise RuntimeError(f"{' '.join(cmd)} failed (exit {res.returncode}):\n{res.stderr[-2000:]}")
    return json.loads(line[0][len("RESULT "):])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("packing")
    ap.add_argument("scene")
    ap.add_argument("--steps", type=int, default=2000, help="LAMMPS steps timed per setting")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--configfile", nargs="+", default=[str(ROOT / "config" / "config.yaml")])
    ap.add_argument("--out")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        _worker(args)
        return 0

    from chuteflow.lab.campaign import merged_config

    cfg = merged_config(args.configfile)
    cfg_file = Path(args.out or "mpi_speed").with_suffix(".config.json")
    cfg_file.write_text(json.dumps(cfg))
    recs: dict[str, list[dict]] = {}
    try:
        for _ in range(args.repeats):
            # pymunk steps about as much simulated time as the LAMMPS setting does
            lmp_dt = float(cfg["simulate"]["lammps"]["dt"])
            chute_dt = None
            for label in ["pymunk", *(f"lammps, {r} rank{'s' * (r > 1)}" for r in args.ranks)]:
                if label == "pymunk":
                    if chute_dt is None:
                        from chuteflow.lab import Scene, scene_params
                        sc = Scene.parse(args.scene)
                        chute_dt = float(scene_params(cfg["simulate"], 2 * sc.half_width, 1,
                                                      sc.column)["numerics"]["dt"])
                    steps = max(int(args.steps * lmp_dt / chute_dt), 3000)
                    rec = measure(args.packing, args.scene, cfg, "pymunk", steps)
                    rec["ranks"] = 1
                else:
                    r = int(label.split(", ")[1].split()[0])
                    rec = (measure(args.packing, args.scene, cfg, "lammps", args.steps)
                           if r == 1 else _on_ranks(args, cfg_file, r))
                    rec["ranks"] = r
                recs.setdefault(label, []).append(rec)
                print(f"{label}: {rec['steps'] / rec['wall_s']:.1f} steps/s", file=sys.stderr,
                      flush=True)
    finally:
        cfg_file.unlink(missing_ok=True)
    text = table(args, recs)
    print(text)
    if args.out:
        Path(args.out).write_text(text)
    return 0


def table(args, recs: dict[str, list[dict]]) -> str:
    first = next(iter(recs.values()))[0]
    lines = [(f"Scene {args.scene} ({first['grains']:,} grains), packing `{args.packing}`; "
              f"{args.repeats} alternating repeats, median rate; config "
              f"{' '.join(args.configfile)}."), "",
             ("| engine | dt | steps/s | grain-steps/s | simulated time per wall second | "
              "core-seconds per unit simulated time | speed-up over 1 rank |"),
             "|---|---|---|---|---|---|---|"]
    one = None
    for label, rs in recs.items():
        rate = statistics.median(r["steps"] / r["wall_s"] for r in rs)
        sim_rate = rate * rs[0]["dt"]
        core_s = rs[0]["ranks"] / sim_rate
        if label.startswith("lammps, 1 "):
            one = sim_rate
        speed = f"{sim_rate / one:.2f}×" if (one and label.startswith("lammps")) else "—"
        lines.append(f"| {label} | {rs[0]['dt']:g} | {rate:,.0f} | {rate * rs[0]['grains']:,.0f} | "
                     f"{sim_rate:.3f} | {core_s:.3g} | {speed} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
