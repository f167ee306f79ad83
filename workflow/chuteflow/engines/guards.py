"""Guards against blow-up and nonsense, every sample."""
from __future__ import annotations

import numpy as np

from .contract import Chute, DEMError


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


SPIKE_FRACTION = 0.01   # samples above overlap_max the guard tolerates: one in a hundred


def check_sustained_overlap(history, overlap_now: float, overlap_max: float, where: str) -> int:
    """The overlap guard over time: stop when the largest overlap exceeds `overlap_max` at two
    consecutive samples, or at more than max(1, 1%) of the samples so far (contacts too soft
    for the time step).  One sample above it is a single collision the solver resolves within
    steps, while a time step too long for its contacts keeps overlapping sample after sample
    (the evidence for both: studies/speed/guard/replay.md).  check_state's limit
    (`overlap_spike_factor` x overlap_max) stops any single sample beyond it.  Returns the
    number of samples above `overlap_max`, this one included."""
    history = list(history)
    above = sum(v > overlap_max for v in history) + (overlap_now > overlap_max)
    n = len(history) + 1
    consecutive = bool(history) and history[-1] > overlap_max and overlap_now > overlap_max
    if consecutive or (overlap_now > overlap_max and above > max(1, SPIKE_FRACTION * n)):
        why = ("at two consecutive samples (previous " f"{history[-1]:.3g})" if consecutive else
               f"at {above} of {n} samples (more than {SPIKE_FRACTION:.0%})")
        raise DEMError(f"{where}: grain overlap {overlap_now:.3g} of a diameter exceeds the guard "
                       f"overlap_max = {overlap_max:g} {why}; contacts too soft: smaller dt, "
                       "more iterations or smaller collision_slop")
    return above
