"""The standard error of a mean, and the seed-level one every stage reports: the seed (one
realisation) is the independent unit, since windows of one run are correlated through it."""
from __future__ import annotations

import math

import numpy as np


def se_of_mean(values) -> float:
    """Standard error of the mean of independent values (their sd over sqrt n)."""
    return float(np.std(values, ddof=1) / math.sqrt(len(values)))


def seed_se(values, seeds, min_seeds: int = 2):
    """Standard error (along axis 0) of the mean of per-window `values` from the seeds'
    means when there are at least `min_seeds` seeds, else from the windows (which misses
    the realisation's own variance); returns (se, basis), basis "seeds" or "windows"."""
    v = np.asarray(values, float)
    seeds = np.asarray(seeds)
    useeds = np.unique(seeds)
    if len(useeds) >= min_seeds:
        per = np.stack([v[seeds == s].mean(axis=0) for s in useeds])
        return per.std(axis=0, ddof=1) / math.sqrt(len(useeds)), "seeds"
    return v.std(axis=0, ddof=1) / math.sqrt(max(len(v), 1)), "windows"
