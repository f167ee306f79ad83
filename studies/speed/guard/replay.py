"""The overlap guard over time, replayed on the trade study's known too-soft settings.

    python studies/speed/guard/replay.py [--travel 25]

Each setting (2b = 16, seed 1, the default config otherwise) runs with the overlap guard off
(overlap_max 1) for `travel` d of plate travel; its per-sample largest overlaps are then put
through the guard rules: the old one (one sample above 3%) and today's (two consecutive
samples above 3%, more than 1% of the samples above 3%, or one above 2 x 3%).  Writes
replay.md beside this script.
"""
from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np
import yaml
from chuteflow import lab
from chuteflow.lab import Scene, scene_params
from chuteflow.lab.benchmarks import DEMError, check_sustained_overlap

HERE = Path(__file__).resolve().parent
CASES = {"production (dt 0.02, 20 iterations, V 0.05)": {},
         "dt 0.05": {"numerics": {"dt": 0.05}},
         "2 iterations": {"numerics": {"iterations": 2}},
         "V 1.0": {"plate_speed": 1.0}}


def first_stop(om: np.ndarray, tol: float, factor: float, rule: str) -> int | None:
    """The first sample index at which `rule` stops the run (None: it never does); "new" is
    the simulate stage's own guard (check_sustained_overlap and the one-sample limit)."""
    for i, v in enumerate(om):
        if rule == "old" and v > tol:
            return i
        if rule == "new":
            if v > factor * tol:
                return i
            try:
                check_sustained_overlap(om[:i], float(v), tol, "replay")
            except DEMError:
                return i
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--travel", type=float, default=25.0)
    a = ap.parse_args(argv)
    cfg = yaml.safe_load(Path("config/config.yaml").read_text())
    sc = Scene(16, 0, 1)
    packing = lab.make_packing(sc, cfg["pack"], cfg["physics"])
    tol, factor = cfg["simulate"]["overlap_max"], cfg["simulate"]["overlap_spike_factor"]
    rows = [("| setting | samples | largest overlap: median / max (% of d) | samples above 3% | "
             "old guard stops at sample | today's guard stops at sample |"), "|---|---|---|---|---|---|"]
    for name, over in CASES.items():
        p = copy.deepcopy(scene_params(cfg["simulate"], sc.width, n_seeds=1, column="lid"))
        for k, v in over.items():
            p[k] = {**p[k], **v} if isinstance(v, dict) else v
        p.update(overlap_max=1.0, overlap_spike_factor=1.0, max_travel=a.travel,
                 min_travel=min(p["min_travel"], a.travel), measure_windows=1)
        try:
            ds = lab.run_scene(sc, packing, cfg["physics"], p, log=sys.stderr)
            om = ds["overlap_max"].values
        except DEMError as exc:   # a blow-up even without the overlap guard
            rows.append(f"| {name} | — | — | — | — | stopped by another guard: {exc} |")
            continue
        above = int((om > tol).sum())
        old, new = first_stop(om, tol, factor, "old"), first_stop(om, tol, factor, "new")
        rows.append(f"| {name} | {len(om)} | {100 * np.median(om):.2f} / {100 * om.max():.2f} | "
                    f"{above} ({100 * above / len(om):.0f}%) | {old if old is not None else 'never'} | "
                    f"{new if new is not None else 'never'} |")
        print(rows[-1], file=sys.stderr)
    text = ("# The overlap guard over time, replayed\n\n"
            f"`python studies/speed/guard/replay.py --travel {a.travel:g}`: 2b = 16, seed 1, "
            "default config, guard off; samples every 0.25 d of plate travel.\n\n"
            + "\n".join(rows) + "\n")
    (HERE / "replay.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
