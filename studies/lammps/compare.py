"""LAMMPS against pymunk on the same 2b = 10 lid scene (smoke settings, one seed), back to
back in one process each: stepping speed, overlaps, u(y).  Usage:
PYTHONPATH=workflow nice -n 15 python studies/lammps/compare.py"""
import copy
import io
import time
from pathlib import Path

import numpy as np
import yaml
from chuteflow import lab
from chuteflow.lab import Scene


def main() -> None:
    cfg = yaml.safe_load(Path("config/smoke.yaml").read_text())
    sc = Scene.parse("w10_t0_lid_free_s1")
    pk = lab.make_packing(Scene(10, 0, 1, column="lid"), cfg["pack"], cfg["physics"], io.StringIO())
    out = {}
    for engine in ("pymunk", "lammps"):
        sim = {**copy.deepcopy(cfg["simulate"]), "engine": engine}
        t0 = time.perf_counter()
        ds = lab.run_scene(sc, pk, cfg["physics"], sim, io.StringIO())
        meas = ds["window_steady"].values == 1
        out[engine] = ds
        print(f"{engine}: wall {time.perf_counter() - t0:.1f} s, {ds.attrs['n_grains']} grains, "
              f"dt {ds.attrs['dt']:g}, travel {ds.attrs['total_travel']:.1f} d, steady "
              f"{ds.attrs['steady']} @ {ds.attrs['steady_travel']:.1f} d, "
              f"{ds.attrs['steps_per_second']:,.0f} steps/s, "
              f"{ds.attrs['grain_steps_per_second']:,.0f} grain-steps/s, "
              f"simulated time per wall second {ds.attrs['steps_per_second'] * ds.attrs['dt']:.1f}, "
              f"overlap mean {float(ds['overlap_mean'].mean()):.4f} max {float(ds['overlap_max'].max()):.4f}, "
              f"measured flux {ds['window_flux'].values[meas].mean():.3f}, "
              f"lid force {ds.attrs['lid_force']:.1f}")
    # u(y) over the measured windows: band grains' dx per plate travel (mass-weighted), 1 d bins
    edges = np.arange(-5, 5.01, 1.0)
    rows = {}
    for engine, ds in out.items():
        tr = ds["sample_travel"].values[ds["record_sample"].values]
        keep = np.zeros(len(tr), bool)
        for a, b, m in zip(ds["window_start"].values, ds["window_end"].values,
                           ds["window_steady"].values):
            if m == 1:
                keep |= (tr > a + 1e-9) & (tr <= b + 1e-9)
        y, dx = ds["y"].values[keep], ds["dx"].values[keep]
        mass = ds["mass"].values[ds["record_grain"].values[keep]]
        k = np.clip(np.digitize(y, edges) - 1, 0, len(edges) - 2)
        st = float(ds.attrs["sample_interval_travel"])
        rows[engine] = (np.bincount(k, mass * dx, len(edges) - 1)
                        / np.bincount(k, mass, len(edges) - 1) / st)
    print("y_centre " + " ".join(f"{c:6.1f}" for c in 0.5 * (edges[1:] + edges[:-1])))
    for engine, u in rows.items():
        print(f"{engine:8s} " + " ".join(f"{v:6.3f}" for v in u))


if __name__ == "__main__":
    main()
