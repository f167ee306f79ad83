"""Guards against blow-up and nonsense, every sample."""
from __future__ import annotations

import numpy as np

from .chute import Chute
from .params import DEMError


def check_state(st: dict, contacts: dict, chute: Chute, where: str, overlap_max: float,
                ke_max: float, x_top: float | None = None,
                overlap_name: str = "overlap_max") -> dict:
    """Guards against blow-up and nonsense; returns diagnostics or raises DEMError."""
    x, y = st["x"], st["y"]
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))
            and np.all(np.isfinite(st["vx"])) and np.all(np.isfinite(st["vy"]))):
        raise DEMError(f"{where}: non-finite grain position or velocity (blow-up)")
    ke = 0.5 * chute.mass * (st["vx"] ** 2 + st["vy"] ** 2)
    ke_mean = float(ke.mean())
    if ke_mean > ke_max:
        raise DEMError(f"{where}: kinetic energy per grain {ke_mean:.3g} m g d exceeds "
                       f"the guard ke_max = {ke_max:g} (blow-up)")
    ov = contacts["overlap"]
    ov_rel = ov / (2 * chute.radius[contacts["a"]]) if len(ov) else np.zeros(0)
    ov_max = float(ov_rel.max()) if len(ov_rel) else 0.0
    if ov_max > overlap_max:
        raise DEMError(f"{where}: grain overlap {ov_max:.3g} of a diameter exceeds the guard "
                       f"{overlap_name} = {overlap_max:g} (contacts too soft: smaller dt, more "
                       "iterations or smaller collision_slop)")
    b = chute.b
    outside = (np.abs(y) > b + 0.5) | (x > chute.plate_x + 0.5)
    if x_top is not None:
        outside |= x < x_top - 0.5
    if np.any(outside):
        i = int(np.nonzero(outside)[0][0])
        raise DEMError(f"{where}: {int(outside.sum())} grain(s) left the channel "
                       f"(e.g. grain {i} at x={x[i]:.2f}, y={y[i]:.2f}; walls at y=+-{b:g}, "
                       f"plate at x={chute.plate_x:.2f})")
    return {"ke_mean": ke_mean, "overlap_max": ov_max,
            "overlap_mean": float(np.clip(ov_rel, 0, None).mean()) if len(ov_rel) else 0.0,
            "n_contacts": int(len(ov))}


def check_sustained_overlap(overlap_prev: float | None, overlap_now: float, overlap_max: float,
                            where: str) -> None:
    """The overlap guard over time: a largest overlap above `overlap_max` at two consecutive
    samples means contacts too soft for the time step, and stops the run.  One sample above
    it is a single collision the impulse solver resolves within steps (a 2b = 28 run at
    2 x 2b margins: one contact at 4.2% of d in one sample, the next sample's largest 0.7%,
    99.9th percentile 0.65-0.9% throughout; studies/margins/README.md); check_state's limit
    (`overlap_spike_factor` x overlap_max) still stops any single sample beyond it."""
    if overlap_prev is not None and overlap_prev > overlap_max and overlap_now > overlap_max:
        raise DEMError(f"{where}: grain overlap {overlap_now:.3g} of a diameter exceeds the guard "
                       f"overlap_max = {overlap_max:g} at two consecutive samples (previous "
                       f"{overlap_prev:.3g}; contacts too soft: smaller dt, more iterations or "
                       "smaller collision_slop)")
