"""The column along its length, and the measured band's force budget, sample by sample.

Every other profile averages over x inside the measured band.  Whether that band sits in a
uniform column (sigma_xx constant along x, the walls carrying the band's whole weight) can
only be seen along x, from plate to lid, so the simulate stage accumulates here, per
window, coarse fields on a grid of cells in (h, y), h = plate_x - x the height above the
plate (the plate's frame, in which the column stands still):

    virial contact stress  sigma_ab = sum_c f_a l_b / A   (contacts by their midpoint)
    area fraction, mass and along-flow displacement of the grains (by their centres)
    wall force along x per slice of h (what the walls carry, against the slice's weight)

and the band's momentum budget along x (Newton on the grains whose centres lie in the band):

    weight + wall + upper cut + lower cut + other = inertia

with the cut terms the forces on band grains from grains outside it (contacts with exactly
one grain in the band: above it, towards the lid, or below it, towards the plate), `other`
plate or lid contacts of band grains (none with the margins), and inertia the band's
momentum change over the sample's last step divided by dt.  For pymunk's impulse solver
this closes exactly (velocities change by gravity and the applied impulses only; damping
off), so the closure tests the contact export and the band bookkeeping; averaged over a
window, inertia -> 0 in steady state and the budget says which term carries the weight.
Kinetic stresses are left out (quasi-static: below 1% of the contact stress in the band).
"""
from __future__ import annotations

import math

import numpy as np

SLICE = 2.0      # along-flow resolution of the column fields (d)
CELL_Y = 2.0     # across-channel resolution of the column fields (d, rounded to fit 2b)

# per-cell fields (h, y), per-slice fields (h), band budget terms, per-y budget terms
CELL_FIELDS = ("sxx", "syy", "sxy", "area", "mass", "mdx", "count")
SLICE_FIELDS = ("wall_fx", "wall_fy")
BUDGET_TERMS = ("weight", "wall", "upper", "lower", "other", "inertia")
BUDGET_Y_TERMS = ("upper", "lower", "wall_lower", "wall_upper")


def grid(half_width: float, column_height: float) -> dict:
    """Slice edges in h (plate to top of the column) and cell edges across the channel."""
    ns = max(1, int(math.ceil(column_height / SLICE)))
    ny = max(1, int(round(2 * half_width / CELL_Y)))
    return {"h_edges": np.arange(ns + 1) * SLICE,
            "y_edges": np.linspace(-half_width, half_width, ny + 1),
            "half_width": float(half_width)}


def _cell_index(h, y, g: dict):
    nh, ny = len(g["h_edges"]) - 1, len(g["y_edges"]) - 1
    ih = np.floor(h / SLICE).astype(np.int64)
    iy = np.clip(np.searchsorted(g["y_edges"], y, side="right") - 1, 0, ny - 1)
    ok = (ih >= 0) & (ih < nh)
    return ih, iy, ok, nh, ny


def sample_fields(st: dict, dx: np.ndarray, ct: dict, geo: dict, plate_x: float,
                  mass: np.ndarray, radius: np.ndarray, g: dict) -> dict:
    """One sample's sums per (h, y) cell and per slice (divided by the cell area later)."""
    nh, ny = len(g["h_edges"]) - 1, len(g["y_edges"]) - 1
    out = {}
    # contacts by their midpoint (grain pairs: half the branch vector; walls, plate, lid:
    # halfway between the grain centre and the contact point)
    mx, my = geo["ax"] - 0.5 * geo["lx"], geo["ay"] - 0.5 * geo["ly"]
    ih, iy, ok, _, _ = _cell_index(plate_x - mx, my, g)
    cell = ih[ok] * ny + iy[ok]
    fx, fy, lx, ly = ct["fx"][ok], ct["fy"][ok], geo["lx"][ok], geo["ly"][ok]
    for key, w in (("sxx", fx * lx), ("syy", fy * ly), ("sxy", 0.5 * (fx * ly + fy * lx))):
        out[key] = np.bincount(cell, weights=w, minlength=nh * ny).reshape(nh, ny)
    ih, iy, ok, _, _ = _cell_index(plate_x - st["x"], st["y"], g)
    cell = ih[ok] * ny + iy[ok]
    for key, w in (("area", math.pi * radius[ok] ** 2), ("mass", mass[ok]),
                   ("mdx", mass[ok] * dx[ok]), ("count", np.ones(int(ok.sum())))):
        out[key] = np.bincount(cell, weights=w, minlength=nh * ny).reshape(nh, ny)
    wall = ct["partner"] == -1
    hw = np.floor((plate_x - st["x"][ct["a"][wall]]) / SLICE).astype(np.int64)
    okw = (hw >= 0) & (hw < nh)
    for key, f in (("wall_fx", ct["fx"][wall]), ("wall_fy", np.abs(ct["fy"][wall]))):
        out[key] = np.bincount(hw[okw], weights=f[okw], minlength=nh)
    return out


def band_budget(st: dict, vx_before: np.ndarray, ct: dict, band: np.ndarray,
                plate_x: float, h_hi: float, mass: np.ndarray, gx: float, dt: float,
                y_edges: np.ndarray) -> dict:
    """The band's forces along x in one sample (force units; + down the flow, towards the
    plate): its weight, the walls', the cuts' (contacts with one grain in the band) and
    plate/lid contacts, against its momentum change over the last step (inertia)."""
    a, partner = ct["a"], ct["partner"]
    grain = partner >= 0
    p_in = np.zeros(len(a), bool)
    p_in[grain] = band[partner[grain]]
    a_in = band[a]
    # force on the band grain: f on a from its partner; -f where only the partner is in
    f_on_band = np.where(a_in, ct["fx"], -ct["fx"])
    cut = grain & (a_in ^ p_in)
    outside = np.where(a_in, partner, a)                     # the grain outside the band
    h_out = plate_x - st["x"][np.where(cut, outside, 0)]
    upper, lower = cut & (h_out > h_hi), cut & (h_out <= h_hi)
    wall = a_in & (partner == -1)
    other = a_in & (partner < -1)
    res = {"weight": float(gx * np.sum(mass[band])),
           "wall": float(np.sum(ct["fx"][wall])),
           "upper": float(np.sum(f_on_band[upper])), "lower": float(np.sum(f_on_band[lower])),
           "other": float(np.sum(ct["fx"][other])),
           "inertia": float(np.sum(mass[band] * (st["vx"][band] - vx_before[band])) / dt)}
    ny = len(y_edges) - 1
    # y of the contact point (cuts: between the two grains; walls: at the wall)
    yc = np.where(grain, st["y"][a] - 0.5 * (st["y"][a] - st["y"][np.maximum(partner, 0)]),
                  ct["cy"])
    iy = np.clip(np.searchsorted(y_edges, yc, side="right") - 1, 0, ny - 1)
    for key, sel in (("upper", upper), ("lower", lower),
                     ("wall_lower", wall & (st["y"][a] < 0)),
                     ("wall_upper", wall & (st["y"][a] >= 0))):
        res["y_" + key] = np.bincount(iy[sel], weights=f_on_band[sel], minlength=ny)
    return res


class ColumnAccumulator:
    """Sums of the column fields and band budget over the samples of the current window;
    `close` appends the window means and starts the next window."""

    def __init__(self, g: dict):
        self.g = g
        self.windows = {k: [] for k in (*CELL_FIELDS, *SLICE_FIELDS, *BUDGET_TERMS,
                                        *("y_" + t for t in BUDGET_Y_TERMS), "n_samples")}
        self._clear()

    def _clear(self):
        self.sums: dict = {}
        self.n = 0

    def add(self, fields: dict, budget: dict) -> None:
        for key, val in (*fields.items(), *budget.items()):
            self.sums[key] = self.sums.get(key, 0.0) + np.asarray(val, float)
        self.n += 1

    def close(self) -> None:
        n = max(self.n, 1)
        nh, ny = len(self.g["h_edges"]) - 1, len(self.g["y_edges"]) - 1
        shapes = {**{k: (nh, ny) for k in CELL_FIELDS}, **{k: (nh,) for k in SLICE_FIELDS},
                  **{k: () for k in BUDGET_TERMS},
                  **{"y_" + k: (ny,) for k in BUDGET_Y_TERMS}}
        for key, shape in shapes.items():
            val = self.sums.get(key)
            self.windows[key].append(np.zeros(shape) if val is None else val / n)
        self.windows["n_samples"].append(self.n)
        self._clear()


def cell_area(g: dict) -> np.ndarray:
    """Area of every (h, y) cell."""
    return np.outer(np.diff(g["h_edges"]), np.diff(g["y_edges"]))
