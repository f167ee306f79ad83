"""Pack stage: a random bidisperse packing of a width, settled under vertical gravity.

Grains are placed by random sequential addition in a loose box (no lattice),
then rain through a viscous background (pymunk velocity damping, so that impacts
stay gentle: terminal speed g / ln(1/damping)) onto the fixed bottom plate and settle until the mean kinetic energy
per grain stays below `ke_tol` (in m g d).  One packing per (width, column, seed)
is reused by every tilt and variant of that width; a scene with margins of its own (the
rotation-blocked one, scene.own_margin_widths) has its own.
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np
import xarray as xr

from ..core.config import pack_params
from ..core.geometry import column_height, grain_count, measurement_margin
from ..core.io import provenance, var, write_dataset
from ..core.scene import Scene, parse_packing_id
from ..engines import pymunk as dem


def random_deposition(width: float, n: int, diameters, fraction_small: float,
                      loose_fraction: float, rng: np.random.Generator):
    """Random sequential addition of n disks in a box of the channel's width.

    Returns radii and positions (x down the channel, plate side at x = 0, so x < 0).
    """
    b = 0.5 * width
    n_small = int(round(fraction_small * n))
    radii = np.array([0.5 * diameters[0]] * n_small + [0.5 * diameters[1]] * (n - n_small))
    rng.shuffle(radii)
    area = np.sum(math.pi * radii ** 2)
    box_h = area / (loose_fraction * width)
    cell = max(diameters)
    grid: dict[tuple[int, int], list[int]] = {}
    xs = np.empty(n)
    ys = np.empty(n)
    for i, r in enumerate(radii):
        for attempt in range(20000):
            if attempt and attempt % 200 == 0:
                box_h *= 1.05  # RSA jams near the walls of narrow boxes: loosen, never fail

            x = -rng.uniform(r, box_h - r)
            y = rng.uniform(-b + r, b - r)
            cx, cy = int(math.floor(x / cell)), int(math.floor(y / cell))
            ok = True
            for gx in (cx - 1, cx, cx + 1):
                for gy in (cy - 1, cy, cy + 1):
                    for j in grid.get((gx, gy), ()):
                        if (xs[j] - x) ** 2 + (ys[j] - y) ** 2 < (radii[j] + r) ** 2:
                            ok = False
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                break
        else:
            raise RuntimeError("random deposition failed to place a grain; lower loose_fraction")
        xs[i], ys[i] = x, y
        grid.setdefault((cx, cy), []).append(i)
    return radii, xs, ys


def make_packing(scene_like: Scene, params: dict, physics_p: dict, log=sys.stderr) -> xr.Dataset:
    """Deposit and settle the grains of one width; returns the packing dataset."""
    p = params
    diam, frac = physics_p["grain_diameters"], physics_p["fraction_small"]
    t_start = time.perf_counter()
    rng = np.random.default_rng([int(scene_like.seed), int(round(scene_like.width * 1000))])
    width, b = scene_like.width, scene_like.half_width
    if width < 2 * max(diam):
        raise ValueError(f"pack: width 2b = {width:g} is smaller than two large grains")
    height = column_height(scene_like, p)
    n = grain_count(width, height, p["packed_fraction"], diam, frac)
    radius, x, y = random_deposition(width, n, diam, frac, p["loose_fraction"], rng)
    physics = dem.Physics.from_params(physics_p)
    numerics = dem.Numerics.from_params(p["numerics"])
    chute = dem.Chute(b, radius, x, y, (1.0, 0.0), physics, numerics,
                      wall_x_range=(x.min() - 2, 2.0), plate_x=0.0, damping=p["damping"])
    # Falling grains may carry at most the potential energy of their drop (g = 1):
    # anything above twice that is a blow-up.
    ke_bound = 2.0 * float(chute.mass.mean()) * float(-x.min()) + 1.0
    st, diag = settle(chute, p, numerics.dt, ke_bound, scene_like.packing_id, log)
    return packing_record(scene_like, p, radius, st, diag, chute.time, t_start, log)


def settle(chute, p: dict, dt: float, ke_bound: float, packing_id: str, log=sys.stderr):
    """Step the deposited grains until at rest (kinetic energy per grain below
    `ke_tol` at `calm_checks` checks in a row), checking overlaps and blow-ups at every
    check; returns the final state and the last check's diagnostics."""
    check_every = max(1, int(round(p["check_interval"] / dt)))
    max_checks = int(math.ceil(p["max_settle_time"] / (check_every * dt)))
    calm = 0
    for k in range(max_checks):
        chute.step(check_every)
        st = chute.state()
        ct = chute.contacts()
        diag = dem.check_state(st, ct, chute, f"pack {packing_id} t={chute.time:.1f}",
                               overlap_max=p["overlap_max"], ke_max=ke_bound)
        calm = calm + 1 if diag["ke_mean"] < p["ke_tol"] else 0
        if k % 20 == 0:
            print(f"[pack {packing_id}] t={chute.time:.1f} KE/grain="
                  f"{diag['ke_mean']:.2e} overlap_max={diag['overlap_max']:.4f}",
                  file=log, flush=True)
        if calm >= p["calm_checks"]:
            return st, diag
    raise dem.DEMError(f"pack {packing_id}: not at rest after "
                       f"{p['max_settle_time']} time units (KE/grain {diag['ke_mean']:.2e}"
                       f" > ke_tol {p['ke_tol']:g})")


def packing_record(scene_like: Scene, p: dict, radius, st: dict, diag: dict,
                   settle_time: float, t_start: float, log=sys.stderr) -> xr.Dataset:
    """The settled grains as the packing dataset, with the column's height and fraction."""
    width, n = scene_like.width, len(radius)
    top = float(np.min(st["x"] - radius))
    area_fraction = float(np.sum(math.pi * radius ** 2) / (width * (0.0 - top)))
    print(f"[pack {scene_like.packing_id}] settled at t={settle_time:.1f}: {n} grains, "
          f"height {-top:.1f} d, area fraction {area_fraction:.3f}", file=log, flush=True)
    ds = xr.Dataset(
        {
            "radius": var(radius, ("grain",), "d", "grain radius"),
            "x": var(st["x"], ("grain",), "d", "grain centre along the channel (plate at 0)"),
            "y": var(st["y"], ("grain",), "d", "grain centre across the channel"),
        },
        coords={"grain": var(np.arange(n), ("grain",), "1", "grain index")},
        attrs={
            "title": f"chuteflow packing {scene_like.packing_id}",
            "width": width, "half_width": scene_like.half_width, "column": scene_like.column,
            "seed": int(scene_like.seed), "n_grains": n,
            "column_height": -top, "area_fraction": area_fraction,
            "measure_height": float(p["measure_height"]),
            "measure_margin": measurement_margin(width, p),
            "settle_time": settle_time, "final_ke_per_grain": diag["ke_mean"],
            "settle_overlap_max": diag["overlap_max"],
            "wall_seconds": time.perf_counter() - t_start,
        },
    )
    return ds


def run(packing_id: str, cfg: dict, out_path: str, log=sys.stderr) -> None:
    """I/O edge of the pack stage: make the packing and write it atomically.  A packing id
    with its own margin (w16_lid_m1_s1) packs with pack.margin_widths set to it."""
    t0 = time.perf_counter()
    scene_like, _ = parse_packing_id(packing_id)
    pack_p = pack_params(packing_id, cfg)["pack"]
    ds = make_packing(scene_like, pack_p, cfg["physics"], log)
    ds.attrs["title"] = f"chuteflow packing {packing_id}"
    ds.attrs["margin_widths"] = float(pack_p["margin_widths"])
    ds.attrs.update(provenance("pack", cfg, time.perf_counter() - t0,
                               scene=scene_like.as_dict()))
    write_dataset(ds, out_path)
