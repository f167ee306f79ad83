"""The band's grains at one sample, drawn as disks coloured by their displacement along the
flow over the plate's since the previous sample (u = dx/dX, the velocity the profiles
average; the README's picture; `python -m chuteflow export --picture`)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .common import plt, save


def draw_grains(frame: dict, half_width: float, title: str, out: Path) -> None:
    """Disks of `frame` (x, y, radius, u = dx/dX) with the flow vertical, downward, as in
    the paper's chute; the walls at y = -b, +b drawn as lines."""
    from matplotlib.collections import EllipseCollection

    x, y, r, u = frame["x"], frame["y"], frame["radius"], frame["u"]
    height = float(x.max() - x.min()) + 2.0
    fig, ax = plt.subplots(figsize=(2.0 + 0.12 * 2 * half_width,
                                    1.0 + 0.12 * height))
    # the flow runs along +x (down the chute): draw x downward
    coll = EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy",
                             offsets=np.column_stack([y, -x]), offset_transform=ax.transData,
                             cmap="viridis", edgecolors="k", linewidths=0.2)
    coll.set_array(u)
    coll.set_clim(0.0, 1.3)
    ax.add_collection(coll)
    for wall in (-half_width, half_width):
        ax.axvline(wall, color="0.3", lw=1.5)
    ax.set_xlim(-half_width - 0.8, half_width + 0.8)
    ax.set_ylim(-float(x.max()) - 1.0, -float(x.min()) + 1.0)
    ax.set_aspect("equal")
    ax.set_xlabel("y / d")
    ax.set_ylabel("−x / d (flow downward)")
    ax.set_title(title, fontsize=8)
    fig.colorbar(coll, ax=ax, label="u = dx/dX (grain over plate displacement)", shrink=0.8)
    save(fig, [out], dpi=150)
