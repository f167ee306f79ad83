"""Sampling: when samples and windows fall, what a window accumulates, what a sample records."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .steady import window_profile


@dataclass(frozen=True)
class Schedule:
    """When to sample and where windows end, in plate travel (d)."""
    steps_per_sample: int
    sample_travel: float
    samples_per_window: int
    window_travel: float
    record_from: float       # grain/contact records start one window before min_travel
    total_samples: int       # up to max_travel
    expected_travel: float   # run length if steady at min_travel (for the progress ETA)

    @classmethod
    def from_params(cls, p: dict, plate_speed: float, dt: float) -> "Schedule":
        steps = max(1, int(round(p["sample_travel"] / (plate_speed * dt))))
        sample_travel = steps * plate_speed * dt
        per_window = max(2, int(round(p["window_travel"] / sample_travel)))
        window_travel = per_window * sample_travel
        return cls(steps, sample_travel, per_window, window_travel,
                   max(0.0, p["min_travel"] - window_travel),
                   int(math.ceil(float(p["max_travel"]) / sample_travel)),
                   p["min_travel"] + (p["measure_windows"] + 1) * window_travel)



class WindowAccumulator:
    """Per-sample band statistics of the current window, reduced when the window ends."""

    def __init__(self, half_width: float, sched: Schedule, bin_width: float):
        self.b, self.sched, self.bin_width = half_width, sched, bin_width
        self.profiles: list[np.ndarray] = []
        self._clear()

    def _clear(self):
        self.moves, self.pressure, self.plate = [], [], []

    def add(self, y_mid, dx, mass, pressure: float, plate_load: float) -> None:
        self.moves.append((y_mid, dx, mass))
        self.pressure.append(pressure)
        self.plate.append(plate_load)

    def close(self) -> dict:
        """Flux (eq. 1), profile change against the previous window, mean pressure and
        plate load; starts the next window."""
        yy, dd, mm = (np.concatenate([w[i] for w in self.moves]) for i in range(3))
        st = self.sched.sample_travel
        flux = float(np.sum(mm * dd) / (np.sum(mm) * st))
        prof = window_profile(yy, dd, st, self.b, self.bin_width)
        change = (float(np.nanmean(np.abs(prof - self.profiles[-1])))
                  if self.profiles else math.inf)
        self.profiles.append(prof)
        out = {"flux": flux, "change": change, "pressure": float(np.mean(self.pressure)),
               "plate_load": float(np.mean(self.plate))}
        self._clear()
        return out



class Recorder:
    """Grain records and contact records of the measured band, sample by sample."""

    GRAIN = ("sample", "grain", "x", "y", "dx", "dy", "vx", "vy", "omega")
    CONTACT = ("sample", "a", "partner", "fx", "fy", "ax", "ay", "lx", "ly", "overlap")

    def __init__(self):
        self.rec = {k: [] for k in self.GRAIN}
        self.con = {k: [] for k in self.CONTACT}

    def add(self, s_id: int, idx, st: dict, st_prev: dict, dxs, ct: dict, geo: dict) -> None:
        rec, con = self.rec, self.con
        rec["sample"].append(np.full(len(idx), s_id, np.int32))
        rec["grain"].append(idx.astype(np.int32))
        for key in ("x", "y", "vx", "vy", "omega"):
            rec[key].append(st[key][idx].astype(np.float32))
        rec["dx"].append(dxs[idx].astype(np.float32))
        rec["dy"].append((st["y"] - st_prev["y"])[idx].astype(np.float32))
        sel = np.nonzero(geo["in_band"])[0]
        con["sample"].append(np.full(len(sel), s_id, np.int32))
        con["a"].append(ct["a"][sel])
        con["partner"].append(ct["partner"][sel])
        for key, arr in (("fx", ct["fx"]), ("fy", ct["fy"]), ("ax", geo["ax"]),
                         ("ay", geo["ay"]), ("lx", geo["lx"]), ("ly", geo["ly"]),
                         ("overlap", ct["overlap"])):
            con[key].append(arr[sel].astype(np.float32))

    def arrays(self) -> tuple[dict, dict]:
        cat = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in self.rec.items()}
        ccat = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in self.con.items()}
        return cat, ccat



def contact_geometry(st: dict, ct: dict, band: np.ndarray) -> dict:
    """Branch vectors (centre a minus centre b, or minus the contact point for walls,
    plate and lid) and which contacts touch the band."""
    a, partner_id = ct["a"], ct["partner"]
    partner = np.maximum(partner_id, 0)
    ax, ay = st["x"][a], st["y"][a]
    lx = np.where(partner_id >= 0, ax - st["x"][partner], ax - ct["cx"])
    ly = np.where(partner_id >= 0, ay - st["y"][partner], ay - ct["cy"])
    return {"ax": ax, "ay": ay, "lx": lx, "ly": ly,
            "in_band": band[a] | ((partner_id >= 0) & band[partner]),
            "both_in_band": band[a] & ((partner_id < 0) | band[partner])}
