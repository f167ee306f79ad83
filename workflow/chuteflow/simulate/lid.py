"""The lid: its saturated Janssen load and the servo that brings it to the plate's reaction."""
from __future__ import annotations

import math

import numpy as np


def lid_force(half_width: float, area_fraction: float, janssen_k_mu: float,
              tilt_deg: float = 0.0) -> float:
    """Force on the lid giving the saturated Janssen stress sigma_x = b cos(theta) / (K mu_w).

    In rho_bulk g d units the saturated along-channel stress of a slot of half-width b
    is b / (K mu_w) (so that the across-channel stress is eq. 3's b / tan(delta)); in a
    tilted bin only g cos(theta) drives the column along the walls (eq. 7), so the
    saturated stress scales with cos(theta).  In simulation units rho_bulk =
    area_fraction (grain density 1).
    """
    return (half_width * math.cos(math.radians(tilt_deg)) / janssen_k_mu
            * area_fraction * 2.0 * half_width)



class LidServo:
    """Brings the lid load to the column's own saturated Janssen stress.

    In a column at saturation the walls carry the whole weight and the plate pushes back
    exactly the lid's load; with an under-loaded lid the stress still grows towards the
    plate (and over-loaded, falls), over a Janssen length b/(K mu) that at 2b = 44 is
    comparable with the margins.  Fixed-point iteration F <- F + gain (F_plate - F) at
    window ends converges by exp(-H K mu / b) per step (H: column height) for gain 1.
    `balance_tol`: steady state needs |F_plate / F - 1| within it."""

    def __init__(self, force: float, gain: float, balance_tol: float, max_change: float):
        self.force, self.gain, self.balance_tol = float(force), float(gain), float(balance_tol)
        self.max_change = float(max_change)

    @classmethod
    def from_params(cls, q: dict | None, force: float) -> "LidServo | None":
        if not q or not q.get("gain", 0.0):
            return None
        return cls(force, q["gain"], q["balance_tol"], q.get("max_change", 0.5))

    @property
    def active(self) -> bool:
        return self.gain > 0.0

    def balanced(self, plate_load: float) -> bool:
        return abs(plate_load / self.force - 1.0) <= self.balance_tol

    def update(self, plate_load: float) -> float:
        step = self.gain * (plate_load - self.force)
        lim = self.max_change * self.force  # one noisy window must not throw the lid off
        self.force += float(np.clip(step, -lim, lim))
        return self.force
