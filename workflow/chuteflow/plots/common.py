"""What every figure shares: the house style, saving, and grids of panels."""
from __future__ import annotations

import math

import matplotlib.pyplot as plt

from ..io import atomic_path, open_dataset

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
