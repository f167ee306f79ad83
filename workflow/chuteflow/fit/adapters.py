"""A profile dataset as the model and NGF fits read it (one adapter for both stages)."""
from __future__ import annotations

import math

import numpy as np

MIN_WEIGHT_SAMPLES = 4  # fit weights from fewer independent samples scatter too much


def fit_weights_se(ds) -> np.ndarray:
    """Standard error of u(y) used to weight the model and NGF fits: from the windows
    (a window's travel apart, uncorrelated: the trade study's lag-1 correlation) when there
    are at least MIN_WEIGHT_SAMPLES of them, never from the profile's seed-level error alone,
    which with 2 seeds rests on 2 samples and inflates the scatter of fitted values
    (tests/test_model.py)."""
    if "u_window" in ds and ds.sizes.get("window", 0) >= MIN_WEIGHT_SAMPLES:
        uw = ds["u_window"].values
        return np.nanstd(uw, axis=0, ddof=1) / math.sqrt(uw.shape[0])
    return ds["u_se"].values


def profile_dict(ds, with_stresses: bool = False) -> dict:
    """The fields of a profile dataset that the model and NGF fits use: binned u and its
    error, geometry, and optionally tau and P = (sigma_x+sigma_y)/2."""
    yb = ds["y_bin"].values
    out = {"y": yb, "u": ds["u"].values, "u_se": fit_weights_se(ds),
           "half_width": float(ds.attrs["half_width"]), "tilt_deg": float(ds.attrs["tilt_deg"]),
           "bin_width": float(yb[1] - yb[0]) if len(yb) > 1 else 1.0}
    if with_stresses:
        out.update(y_stress=ds["y"].values, tau=ds["tau"].values,
                   P=0.5 * (ds["sigma_x"].values + ds["sigma_y"].values))
    return out


def usable(ds) -> bool:
    """A profile the model fits may use: a free bin (no blocked wall) that passed the
    flux condition eq. 1."""
    return ds.attrs["variant"] == "free" and bool(int(ds["flux_check"]))
