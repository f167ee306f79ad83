"""What every figure shares: the house style, saving, and grids of panels."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")   # files only, no display (every drawing module imports this one)
import matplotlib.pyplot as plt
import numpy as np

from ..core.io import atomic_path, open_dataset
from ..core.stats import seed_se

plt.rcParams.update({"font.size": 9, "axes.labelsize": 9, "legend.fontsize": 7,
                     "figure.constrained_layout.use": True})


def save(fig, outputs, dpi):
    for out in outputs:
        with atomic_path(out) as tmp:
            fig.savefig(tmp, dpi=dpi)
    plt.close(fig)


def open_profiles(paths):
    return [open_dataset(p, stage="profile") for p in paths]


def finish_grid(fig, axes, n_used, title, outputs, dpi):
    """Blank the unused panels of a grid, title it, save it."""
    for ax in list(axes.flat)[n_used:]:
        ax.axis("off")
    fig.suptitle(title)
    save(fig, outputs, dpi)


def panels(n, height=2.4):
    """A grid of n panels sharing the y axis, at most 4 to a row."""
    rows, cols = _grid(n)
    return plt.subplots(rows, cols, figsize=(2.3 * cols, height * rows), squeeze=False,
                        sharey=True)


def _grid(n):
    n = max(n, 1)   # a preset without such scenes (e.g. no tilts) still gets a figure
    cols = min(n, 4)
    rows = int(math.ceil(n / cols))
    return rows, cols


def scene_title(d) -> str:
    """A profile's scene with units: "2b = 16 d", "2b = 8 d, θ = 45°"."""
    t = float(d.attrs["tilt_deg"])
    return (f"2b = {float(d.attrs['width']):g} d" + (f", θ = {t:g}°" if t else "")
            + (" (rotation blocked)" if d.attrs.get("variant") == "blocked" else ""))


def band(ax, x, value, se, color="0.8", alpha=1.0, **kw):
    """value ± 2 se as a shaded band."""
    value, se = np.asarray(value, float), np.asarray(se, float)
    ax.fill_between(x, value - 2 * se, value + 2 * se, color=color, alpha=alpha, lw=0, **kw)


def seed_mean_se(per_window, seeds):
    """Mean over windows (axis 0) of a derived per-window quantity and its standard error
    the way the profile stage gives every field's (chuteflow.profile.coarse._mean_se): from the
    seed means when there are >= 2 seeds, else from the windows."""
    v = np.asarray(per_window, float)
    return v.mean(axis=0), seed_se(v, seeds)[0]


def window_seeds(d):
    """The seed of every window of a combined profile (one seed when not recorded)."""
    return d["seed"].values if "seed" in d else np.zeros(d.sizes["window"], int)
