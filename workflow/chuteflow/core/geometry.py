"""The column a scene needs: its packed height, the margins around the measured band and
its grain count (pure arithmetic, for the pack stage and the cluster resources alike)."""
from __future__ import annotations

import math

from .scene import Scene


def grain_count(width: float, height: float, area_fraction: float, diameters, fraction_small):
    d_s, d_l = diameters
    mean_area = math.pi / 4 * (fraction_small * d_s ** 2 + (1 - fraction_small) * d_l ** 2)
    return max(2, int(round(area_fraction * width * height / mean_area)))


def column_height(scene: Scene, p: dict) -> float:
    """Packed column height: band + margins under a lid; for a free-surface column either
    `full_janssen_lengths` Janssen lengths b/(K mu) above the band (whose plate-side margin
    is the lid scene's, so the two differ only at the top: saturated to 1 - exp(-n)), or a
    fixed `full_height` (the experiment's 480 d) where that is null."""
    margin = measurement_margin(scene.width, p)
    if scene.column == "full":
        n = p.get("full_janssen_lengths")
        if n is None:
            return float(p["full_height"])
        return float(margin + p["measure_height"] + n * 0.5 * scene.width / p["full_k_mu"])
    return float(p["measure_height"] + 2 * margin)


def measurement_margin(width: float, p: dict) -> float:
    """Distance kept between the measured band and the lid or plate (in d):
    margin_widths x 2b, at least margin_min and at most margin_max (the trade study)."""
    m = max(p["margin_min"], p["margin_widths"] * width)
    return float(min(m, p.get("margin_max", math.inf)))


def periodic_length(width: float, q: dict, rod_spacing: float = 1.0) -> float:
    """The period L of a periodic bin 2b = width (scenes.column: periodic):
    `simulate.periodic.length` (`q`), or by default max(2b, min_length) rounded up to whole
    rods.  A period of 2b keeps the arches that span the channel uncut, and min_length is
    several correlation lengths of the velocity fluctuations along the flow; a longer period
    leaves the widths unchanged (studies/periodic/length.md; the equivalence with the lid
    scene at every width: studies/periodic/README.md)."""
    L = q.get("length")
    if L is None:
        L = max(float(width), float(q.get("min_length", 20.0)))
        L = math.ceil(L / rod_spacing - 1e-9) * rod_spacing
    return float(L)
