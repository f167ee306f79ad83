"""Grain states and contact records from LAMMPS arrays, in grain order and with partners
coded as grain indices or WALL / PLATE / LID (the pymunk engine's contract,
`chuteflow.engines.pymunk.export`)."""
from __future__ import annotations

import numpy as np

from ..contract import LID, PLATE, WALL
from .script import GRAIN, LID_T, PLATE_T, ROD


def partner_codes(types: np.ndarray) -> np.ndarray:
    """Code of every atom id (index = id; entry 0 unused): grain index, or WALL/PLATE/LID.
    Grains are ids 1..n in grain order."""
    codes = np.full(len(types) + 1, WALL, dtype=np.int32)
    grain = np.nonzero(types == GRAIN)[0]
    codes[grain + 1] = grain
    codes[1:][types == ROD] = WALL
    codes[1:][types == PLATE_T] = PLATE
    codes[1:][types == LID_T] = LID
    return codes


def by_id(ids: np.ndarray, values: np.ndarray, n_ids: int) -> np.ndarray:
    """Rows of a per-atom array (LAMMPS' local order) rearranged by atom id."""
    out = np.empty((n_ids + 1,) + values.shape[1:], dtype=values.dtype)
    out[ids] = values
    return out


def contacts(pair_vals, pair_ids, pos_by_id: np.ndarray, radius_by_id: np.ndarray,
             codes: np.ndarray, period_x: float | None = None) -> dict:
    """Contacts from `compute pair/local dist fx fy p1 p2` and `compute property/local
    patom1 patom2` (both `cutoff radius`: touching pairs only, in the same order).

    (fx, fy) is the normal force on patom1 (including damping), (p1, p2) the tangential
    force on patom1.  Returned: grain a, partner, the force on a, the contact point (the
    midpoint of the two surface points on the line of centres, as pymunk's) and the overlap;
    sorted canonically.  With `period_x` (a box periodic along x) the partner is its image
    nearest to a, and the contact point lies between a and that image."""
    if pair_vals is None or pair_ids is None or len(pair_vals) == 0:
        return _empty()
    vals = np.asarray(pair_vals, float).reshape(-1, 5)
    ids = np.asarray(pair_ids).reshape(-1, 2).astype(np.int64)
    if len(vals) != len(ids):
        raise RuntimeError(f"LAMMPS pair/local ({len(vals)}) and property/local "
                           f"({len(ids)}) list different pairs")
    i, j = ids[:, 0], ids[:, 1]
    ci = codes[i]
    dist = vals[:, 0]
    fx, fy = vals[:, 1] + vals[:, 3], vals[:, 2] + vals[:, 4]
    # make a always a grain: swap where only j is one (force on j = - force on i)
    swap = ci < 0
    a_id, b_id = np.where(swap, j, i), np.where(swap, i, j)
    sign = np.where(swap, -1.0, 1.0)
    keep = codes[a_id] >= 0
    a_id, b_id, sign, dist = a_id[keep], b_id[keep], sign[keep], dist[keep]
    fx, fy = sign * fx[keep], sign * fy[keep]
    pa, pb = pos_by_id[a_id], pos_by_id[b_id]
    if period_x is not None:
        pb = pb.copy()
        pb[:, 0] += period_x * np.round((pa[:, 0] - pb[:, 0]) / period_x)
    ra, rb = radius_by_id[a_id], radius_by_id[b_id]
    n = (pa - pb) / dist[:, None]             # unit normal from partner to grain
    c = 0.5 * ((pa - ra[:, None] * n) + (pb + rb[:, None] * n))
    a, partner = codes[a_id], codes[b_id]
    order = np.lexsort((c[:, 1], c[:, 0], partner, a))
    return {"a": a[order].astype(np.int32), "partner": partner[order].astype(np.int32),
            "fx": fx[order], "fy": fy[order], "cx": c[order, 0], "cy": c[order, 1],
            "overlap": (ra + rb - dist)[order]}


def _empty() -> dict:
    z = np.zeros(0)
    return {"a": np.zeros(0, np.int32), "partner": np.zeros(0, np.int32), "fx": z,
            "fy": z.copy(), "cx": z.copy(), "cy": z.copy(), "overlap": z.copy()}
