"""Bounded least squares from several starting points, shared by every fit stage.

The plug-parabola fit (fits), the eq. 4 fit (model) and the NGF fit (ngf) each run
scipy's trust-region least squares from several starts and keep the lowest cost; a
parameter within AT_BOUND_RTOL/ATOL of a bound is flagged, never returned silently.
"""
from __future__ import annotations

import numpy as np
from scipy import optimize

AT_BOUND_RTOL, AT_BOUND_ATOL = 1e-5, 1e-6
# Smallest standard error used as a fit weight: a bin whose windows agree exactly (or a
# single-window profile) must not get an infinite weight; 1e-3 of the plate speed is
# well below any measured u(y) error (>= 0.005).
SE_FLOOR = 1e-3


def multistart(resid, starts, lo, hi, skip=()):
    """Best converged `scipy.optimize.least_squares` result over `starts` (or None).
    Starts raising one of the exception types `skip` are passed over."""
    best = None
    for x0 in starts:
        try:
            r = optimize.least_squares(resid, x0, bounds=(lo, hi), method="trf")
        except skip:
            continue
        if r.success and (best is None or r.cost < best.cost):
            best = r
    return best


def at_bound(x, lo, hi) -> bool:
    """True if any parameter sits on its lower or upper bound (one rule for every fit)."""
    x, lo, hi = (np.asarray(a, float) for a in (x, lo, hi))
    return bool(np.any(np.isclose(x, lo, rtol=AT_BOUND_RTOL, atol=AT_BOUND_ATOL)
                       | np.isclose(x, hi, rtol=AT_BOUND_RTOL, atol=AT_BOUND_ATOL)))
