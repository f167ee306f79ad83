"""DEM speed benchmark (prints numbers; not a test).

1. Overhead of the simulate stage (sampling, contacts, guards, progress) against a bare
   `space.step` loop over the same scene and number of steps (target <= 1.05x).
2. Grain-steps per second against system size, and the growth exponent of the cost.
3. (--compare) the speed settings of `simulate.numerics` (grain creation order, spatial
   index, threads) against each other on the same packings, timed interleaved in one
   process so that the ratios hold whatever else the machine does.
4. (--profile) where the time of one step goes inside Chipmunk (py-spy --native): solver,
   broad phase, narrow phase, the rest; against the number of grains.

    python studies/speed/dem_speed.py [--sizes 500 2000 8000] [--steps 400]
    python studies/speed/dem_speed.py --packings results/packings/*.nc --stack 2 4
    python studies/speed/dem_speed.py --compare --packings results/packings/w{10,16,28,44}_lid_s1.nc \
        --stack 1 2 4 5 --markdown studies/speed/benchmark.md     # the README table
    python studies/speed/dem_speed.py --profile --packings results/packings/w44_lid_s1.nc --stack 1 4

With --packings the sizes come from settled packings of a reproduction (each also stacked
`--stack` times along the channel, which is quick where settling 8,000 grains is not).
"""
import argparse
import copy
import math
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from chuteflow import lab
from chuteflow.lab import Scene
from chuteflow.lab.benchmarks import lid_force, measurement_margin

dem = lab.engine("pymunk")

ROOT = Path(__file__).resolve().parents[2]


def packing_with(n_grains, width, cfg):
    """A lid packing of `width` holding about n_grains grains."""
    p = copy.deepcopy(cfg["pack"])
    height = n_grains * (math.pi / 4 * 1.04) / (p["packed_fraction"] * width)
    p["measure_height"] = max(2.0, height - 2 * measurement_margin(width, p))
    return lab.make_packing(Scene(width, 0, 1), p, cfg["physics"], log=open("/dev/null", "w"))


def lid_chute(pk, cfg, **numerics_over):
    """The packing as a lid run at the config's numerics (with overrides), flowing."""
    b = float(pk.attrs["half_width"])
    num = dem.Numerics.from_params({**cfg["simulate"]["numerics"], **numerics_over})
    top = float((pk["x"] - pk["radius"]).min())
    c = dem.Chute(b, pk["radius"].values, pk["x"].values, pk["y"].values, (1.0, 0.0),
                  dem.Physics.from_params(cfg["physics"]), num, wall_x_range=(top - 5, 200),
                  plate_x=0.0, lid_x=top, lid_force=lid_force(b, 0.8, 0.35))
    c.set_plate_velocity(cfg["simulate"]["plate_speed"])
    c.step(50)
    return c


def bare_rate(pk, cfg, steps):
    c = lid_chute(pk, cfg)
    num = c.numerics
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


# The speed settings compared by --compare (simulate.numerics overrides); the first is the
# behaviour before the speed settings (studies/speed/README.md), the second today's default.
VARIANTS = {
    "before (tree, grain order)": {"spatial_order": False, "spatial_hash_above": None},
    "default (channel order, hash > 2,000)": {"spatial_order": True, "spatial_hash_above": 2000},
    "channel order, tree": {"spatial_order": True, "spatial_hash_above": None},
    "grain order, hash": {"spatial_order": False, "spatial_hash_above": 0},
    "default + 2 threads": {"spatial_order": True, "spatial_hash_above": 2000, "threads": 2},
}


def _compare_one(path, copies, cfg, steps, chunk=20):
    """Seconds per step of every variant on one packing, interleaved in chunks (median)."""
    import xarray as xr

    pk = stacked(xr.open_dataset(path, engine="netcdf4").load(), copies)
    chutes = {k: lid_chute(pk, cfg, **v) for k, v in VARIANTS.items()}
    times = {k: [] for k in VARIANTS}
    dt = float(cfg["simulate"]["numerics"]["dt"])
    for _ in range(max(1, steps // chunk)):
        for k, c in chutes.items():
            t0 = time.perf_counter()
            for _ in range(chunk):
                c.space.step(dt)
            times[k].append((time.perf_counter() - t0) / chunk)
    n = next(iter(chutes.values())).n
    return n, {k: float(np.median(v)) for k, v in times.items()}


def compare(args, cfg):
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    rows = []
    for path in args.packings:
        for copies in sorted(set([1] + list(args.stack))):
            with ctx.Pool(1) as pool:
                n, t = pool.apply(_compare_one, (path, copies, cfg, args.steps))
            rows.append((n, t))
            base = t[next(iter(VARIANTS))]
            print(f"{n:6d} grains: " + ", ".join(
                f"{k} {n / v / 1e6:.3f} M ({base / v:.2f}x)" for k, v in t.items()), flush=True)
    rows.sort(key=lambda r: r[0])
    ns = np.log([r[0] for r in rows])
    exps = {k: (float(np.polyfit(ns, np.log([r[1][k] for r in rows]), 1)[0])
                if len(set(ns)) > 1 else math.nan) for k in VARIANTS}
    for k, e in exps.items():
        print(f"cost per step ~ N^{e:.2f} over {rows[0][0]}-{rows[-1][0]} grains: {k}")
    if args.markdown:
        Path(args.markdown).parent.mkdir(parents=True, exist_ok=True)
        Path(args.markdown).write_text(markdown(rows, exps, cfg, args))
        print(f"wrote {args.markdown}")


def _machine():
    import platform

    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, {platform.node()}"


def markdown(rows, exps, cfg, args):
    """The README's benchmark table: grain-steps/s per size and variant, the exponents, and
    what the full column and the paper preset cost at these rates."""
    import datetime

    names = list(VARIANTS)
    cmd = " ".join(["python studies/speed/dem_speed.py", *sys.argv[1:]])
    head = (f"Measured {datetime.date.today().isoformat()} on {_machine()} with `{cmd}` "
            f"(bare `space.step`, {args.steps} steps a variant, interleaved in one process per "
            f"size; {cfg['simulate']['numerics']['iterations']} solver iterations).")
    out = [head, "",
           "| grains | " + " | ".join(f"{k}: M grain-steps/s" for k in names) + " |",
           "|---" * (len(names) + 1) + "|"]
    base = names[0]
    for n, t in rows:
        out.append(f"| {n:,} | " + " | ".join(
            f"{n / t[k] / 1e6:.3f}" + ("" if k == base else f" ({t[base] / t[k]:.2f}x)")
            for k in names) + " |")
    out.append("| cost exponent | " + " | ".join(f"N^{exps[k]:.2f}" for k in names) + " |")
    # full column at 2b = 44: the experiment's 480 d (`pack.full_height`), at the default's rate
    big = [(n, t) for n, t in rows if n > 15000]
    if big:
        n, t = min(big, key=lambda r: abs(r[0] - 20700))
        per_step = t[names[1]] * 20700 / n
        steps = 50.0 / (0.1 * 0.01)   # 20 d onset + 3 windows of 10 d at V 0.1, dt 0.01
        out += ["", (f"At these rates the experiment's full column at 2b = 44 (≈ 20,700 grains, "
                     f"scaled from {n:,}) takes {per_step * steps / 3600:.2f} core-hours for one "
                     f"run of the default travel (50 d, {steps:,.0f} steps), "
                     f"{t[base] * 20700 / n * steps / 3600:.2f} before issue 14.")]
    return "\n".join(out) + "\n"


PHASES = [("solver", ("cpArbiterApplyImpulse",)),
          ("narrow phase", ("cpSpaceCollideShapes",)),
          ("broad phase", ("ReindexQuery", "cpBBTreeReindex", "cpSpaceHashReindex")),
          ("contact setup", ("cpArbiterPreStep", "cpArbiterApplyCachedImpulse",
                             "cpHashSetFilter", "cpArbiterUpdate")),
          ("integration", ("cpBodyUpdateVelocity", "cpBodyUpdatePosition", "VelocityFunc"))]


def phase_split(raw_lines):
    """Share of the samples inside cpSpaceStep spent in each phase (py-spy raw format)."""
    counts, total = dict.fromkeys([p for p, _ in PHASES] + ["other"], 0), 0
    for line in raw_lines:
        stack, _, n = line.rpartition(" ")
        frames = [f.split(" (")[0] for f in stack.split(";")]
        if "cpSpaceStep" not in frames:
            continue
        below = frames[frames.index("cpSpaceStep") + 1:]
        total += int(n)
        for phase, keys in PHASES:
            if any(k in f for f in below for k in keys):
                counts[phase] += int(n)
                break
        else:
            counts["other"] += int(n)
    return {k: v / total for k, v in counts.items()} if total else {}


def profile(args, cfg):
    import shutil
    import subprocess
    import tempfile

    spy = shutil.which("py-spy") or str(Path(sys.executable).with_name("py-spy"))
    if not Path(spy).exists():
        raise SystemExit("error: --profile needs py-spy (pip install py-spy)")
    for path in args.packings:
        for copies in sorted(set([1] + list(args.stack))):
            with tempfile.NamedTemporaryFile(suffix=".txt") as tmp:
                subprocess.run([spy, "record", "--native", "-r", "250", "-f", "raw", "-o",
                                tmp.name, "--", sys.executable, __file__, "--config",
                                args.config, "--_steps-only", path, str(copies),
                                str(args.steps)], check=True, capture_output=True)
                split = phase_split(Path(tmp.name).read_text().splitlines())
            print(f"{Path(path).stem} x{copies}: " + ", ".join(
                f"{k} {100 * v:.0f}%" for k, v in split.items()), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[500, 2000, 8000])
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--config", default=str(ROOT / "config" / "config.yaml"))
    ap.add_argument("--packings", nargs="*", default=[])
    ap.add_argument("--stack", type=int, nargs="+", default=[1],
                    help="also time each packing stacked this many times along the channel")
    ap.add_argument("--skip-overhead", action="store_true")
    ap.add_argument("--compare", action="store_true",
                    help="time the speed settings against each other (needs --packings)")
    ap.add_argument("--markdown", help="with --compare: write the table to this file")
    ap.add_argument("--profile", action="store_true",
                    help="split the step time into Chipmunk's phases (needs py-spy, --packings)")
    ap.add_argument("--_steps-only", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args()
    cfg = yaml.safe_load(Path(args.config).read_text())
    if args._steps_only:   # the process that --profile samples
        import xarray as xr

        path, copies, steps = args._steps_only
        c = lid_chute(stacked(xr.open_dataset(path).load(), int(copies)), cfg)
        c.step(int(steps))
        return
    if (args.compare or args.profile) and not args.packings:
        raise SystemExit("error: --compare and --profile need --packings")
    if args.compare:
        compare(args, cfg)
        return
    if args.profile:
        profile(args, cfg)
        return

    if args.packings:
        scaling_from_packings(args, cfg)
        return
    # 1. Stage overhead on the reference scene, same steps both ways.
    sc = Scene(16, 0, 1)
    quiet = open(os.devnull, "w")  # noqa: SIM115 - a sink for the stage logs, closed at exit
    pk = lab.make_packing(sc, cfg["pack"], cfg["physics"], log=quiet)
    p = copy.deepcopy(cfg["simulate"])
    p.update(min_travel=2.0, window_travel=1.0, measure_windows=2, max_travel=4.0,
             steady_flux_tol=1.0, steady_profile_tol=1e9, progress_seconds=1e9)
    t0 = time.perf_counter()
    ds = lab.run_scene(sc, pk, cfg["physics"], p, log=quiet)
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
