"""DEM speed benchmark (prints numbers; not a test).

1. Overhead of the simulate stage (sampling, contacts, guards, progress) against a bare
   `space.step` loop over the same scene and number of steps (target <= 1.05x).
2. Grain-steps per second against system size, and the growth exponent of the cost.

    python workflow/benchmarks/dem_speed.py [--sizes 500 2000 8000] [--steps 400]
    python workflow/benchmarks/dem_speed.py --packings results/packings/*.nc --stack 2 4

With --packings the sizes come from settled packings of a reproduction (each also stacked
`--stack` times along the channel, which is quick where settling 8,000 grains is not).
"""
import argparse
import copy
import math
import os
import resource
import time
from pathlib import Path

import numpy as np
import yaml
from chuteflow import dem, pack, simulate
from chuteflow.scene import Scene

ROOT = Path(__file__).resolve().parents[2]


def packing_with(n_grains, width, cfg):
    """A lid packing of `width` holding about n_grains grains."""
    p = copy.deepcopy(cfg["pack"])
    height = n_grains * (math.pi / 4 * 1.04) / (p["packed_fraction"] * width)
    p["measure_height"] = max(2.0, height - 2 * pack.measurement_margin(width, p))
    return pack.make_packing(Scene(width, 0, 1), p, cfg["physics"], log=open("/dev/null", "w"))


def bare_rate(pk, cfg, steps):
    b = float(pk.attrs["half_width"])
    num = dem.Numerics.from_params(cfg["simulate"]["numerics"])
    top = float((pk["x"] - pk["radius"]).min())
    c = dem.Chute(b, pk["radius"].values, pk["x"].values, pk["y"].values, (1.0, 0.0),
                  dem.Physics.from_params(cfg["physics"]), num, wall_x_range=(top - 5, 200),
                  plate_x=0.0, lid_x=top, lid_force=simulate.lid_force(b, 0.8, 0.35))
    c.set_plate_velocity(cfg["simulate"]["plate_speed"])
    c.step(50)
    t0 = time.perf_counter()
    step, dt = c.space.step, num.dt
    for _ in range(steps):
        step(dt)
    return (time.perf_counter() - t0) / steps, c.n


def stacked(pk, copies):
    """The packing repeated `copies` times along the channel (upwards)."""
    import xarray as xr

    if copies == 1:
        return pk
    h = float(pk.attrs["column_height"]) + 0.1
    parts = [pk.assign(x=pk["x"] - k * h) for k in range(copies)]
    out = xr.concat(parts, dim="grain")
    out.attrs.update(pk.attrs, column_height=copies * h)
    return out


def _measure(path, copies, cfg, steps):
    """One size in a fresh process: (grains, seconds per step, peak RSS in MB)."""
    import xarray as xr

    pk = stacked(xr.open_dataset(path, engine="netcdf4").load(), copies)
    per_step, n = bare_rate(pk, cfg, steps)
    return n, per_step, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def scaling_from_packings(args, cfg):
    import multiprocessing as mp

    rows = []
    ctx = mp.get_context("spawn")
    for path in args.packings:
        for copies in sorted(set([1] + list(args.stack))):
            with ctx.Pool(1) as pool:
                n, per_step, rss = pool.apply(_measure, (path, copies, cfg, args.steps))
            rows.append((n, per_step, rss))
            print(f"{n:6d} grains ({Path(path).stem} x{copies}): {1 / per_step:8.1f} steps/s, "
                  f"{n / per_step:10,.0f} grain-steps/s, peak RSS {rss:.0f} MB", flush=True)
    rows.sort()
    ns, ts = np.log([r[0] for r in rows]), np.log([r[1] for r in rows])
    print(f"cost per step ~ N^{np.polyfit(ns, ts, 1)[0]:.2f} over {rows[0][0]}-{rows[-1][0]} "
          f"grains (goal <= 1.1)")
    big = [r for r in rows if r[0] >= 2000]
    if len(big) >= 2:
        print(f"  above 2,000 grains: N^{np.polyfit(np.log([r[0] for r in big]), np.log([r[1] for r in big]), 1)[0]:.2f}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[500, 2000, 8000])
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--config", default=str(ROOT / "config" / "config.yaml"))
    ap.add_argument("--packings", nargs="*", default=[])
    ap.add_argument("--stack", type=int, nargs="+", default=[1],
                    help="also time each packing stacked this many times along the channel")
    ap.add_argument("--skip-overhead", action="store_true")
    args = ap.parse_args()
    cfg = yaml.safe_load(Path(args.config).read_text())

    if args.packings:
        scaling_from_packings(args, cfg)
        return
    # 1. Stage overhead on the reference scene, same steps both ways.
    sc = Scene(16, 0, 1)
    quiet = open(os.devnull, "w")  # noqa: SIM115 - a sink for the stage logs, closed at exit
    pk = pack.make_packing(sc, cfg["pack"], cfg["physics"], log=quiet)
    p = copy.deepcopy(cfg["simulate"])
    p.update(min_travel=2.0, window_travel=1.0, measure_windows=2, max_travel=4.0,
             steady_flux_tol=1.0, steady_profile_tol=1e9, progress_seconds=1e9)
    t0 = time.perf_counter()
    ds = simulate.run_scene(sc, pk, cfg["physics"], p, log=quiet)
    stage = time.perf_counter() - t0
    per_step, n = bare_rate(pk, cfg, int(ds.attrs["steps"]))
    bare = per_step * ds.attrs["steps"]
    print(f"simulate stage, {sc.id}: {ds.attrs['steps']} steps, {n} grains: stage "
          f"{stage:.2f} s vs bare space.step loop {bare:.2f} s -> {stage / bare:.3f}x "
          f"(target <= 1.05x)")

    # 2. Cost against size.
    rows = []
    for n_target in args.sizes:
        width = 10.0 if n_target <= 1000 else (16.0 if n_target <= 3000 else 44.0)
        pk = packing_with(n_target, width, cfg)
        per_step, n = bare_rate(pk, cfg, args.steps)
        rows.append((n, per_step))
        print(f"{n:6d} grains (2b = {width:g}): {1 / per_step:8.1f} steps/s, "
              f"{n / per_step:10,.0f} grain-steps/s")
    if len(rows) >= 2:
        ns, ts = np.log([r[0] for r in rows]), np.log([r[1] for r in rows])
        print(f"cost per step ~ N^{np.polyfit(ns, ts, 1)[0]:.2f} (goal <= 1.1)")
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
