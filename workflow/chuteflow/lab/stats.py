"""Small statistics of study comparisons: a difference whose errors come from few seeds is a
Student's t, not a normal z (studies/periodic/compare.md states the rule that uses these)."""
from __future__ import annotations

import math

import numpy as np
from scipy import stats


def welch_dof(va: float, na: float, vb: float, nb: float) -> float:
    """Welch-Satterthwaite degrees of freedom of a difference whose two variances va, vb
    have na, nb degrees of freedom (inf: known)."""
    den = (va * va / na if np.isfinite(na) else 0.0) + (vb * vb / nb if np.isfinite(nb) else 0.0)
    return (va + vb) ** 2 / den if den > 0 else math.inf


def normal_equivalent(z: float, dof: float) -> float:
    """The normal z with the same two-sided tail probability as Student's t = z at `dof`, so
    that a difference over errors from few seeds is read at its real weight."""
    if not np.isfinite(z) or not np.isfinite(dof):
        return z
    return float(math.copysign(stats.norm.isf(stats.t.sf(abs(z), dof)), z))
