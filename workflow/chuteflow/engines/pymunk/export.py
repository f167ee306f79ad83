"""Grain states and contacts out of a pymunk space in bulk (pymunk.batch; no per-body Python
loops), in grain order and with partners coded as grain indices or WALL / PLATE / LID."""
from __future__ import annotations

import numpy as np
import pymunk.batch as pb

from .params import LID, PLATE, WALL


class BatchExport:
    """Maps pymunk body ids to our indices once; batch output is in Chipmunk's order."""

    def __init__(self, bodies: list, static_id: int, plate_id: int, lid_id: int | None):
        ids = np.array([bd.id for bd in bodies], dtype=np.int64)
        self.n = len(bodies)
        self._id_sorted = np.sort(ids)
        self._id_to_index = np.argsort(ids)
        self._static_id, self._plate_id, self._lid_id = static_id, plate_id, lid_id
        self._bbuf = pb.Buffer()
        self._abuf = pb.Buffer()
        self._bfields = (pb.BodyFields.BODY_ID | pb.BodyFields.POSITION | pb.BodyFields.ANGLE
                         | pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY)
        self._afields = (pb.ArbiterFields.BODY_A_ID | pb.ArbiterFields.BODY_B_ID
                         | pb.ArbiterFields.TOTAL_IMPULSE | pb.ArbiterFields.CONTACT_COUNT
                         | pb.ArbiterFields.POINT_A_1 | pb.ArbiterFields.POINT_B_1
                         | pb.ArbiterFields.DISTANCE_1)
        self._alayout = pb.get_arbiter_layout(self._afields)
        self._blayout = pb.get_body_layout(self._bfields)

    def _map_ids(self, ids: np.ndarray) -> np.ndarray:
        out = np.full(ids.shape, WALL, dtype=np.int32)
        pos = np.searchsorted(self._id_sorted, ids)
        pos = np.clip(pos, 0, len(self._id_sorted) - 1)
        is_grain = self._id_sorted[pos] == ids
        out[is_grain] = self._id_to_index[pos[is_grain]]
        out[ids == self._plate_id] = PLATE
        if self._lid_id is not None:
            out[ids == self._lid_id] = LID
        return out

    def state(self, space) -> dict:
        """Positions, angles, velocities and spins of all grains, in grain order."""
        buf = self._bbuf
        buf.clear()
        pb.get_space_bodies(space, self._bfields, buf)
        ids = np.frombuffer(buf.int_buf(), dtype=np.uintp).astype(np.int64)
        fl = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(len(ids), self._blayout.float_stride)
        idx = self._map_ids(ids)
        keep = idx >= 0
        order = np.empty(self.n, dtype=np.int64)
        order[idx[keep]] = np.nonzero(keep)[0]
        fl = fl[order]
        lay = self._blayout
        p0 = lay[pb.BodyFields.POSITION][0]
        v0 = lay[pb.BodyFields.VELOCITY][0]
        return {"x": fl[:, p0].copy(), "y": fl[:, p0 + 1].copy(),
                "angle": fl[:, lay[pb.BodyFields.ANGLE][0]].copy(),
                "vx": fl[:, v0].copy(), "vy": fl[:, v0 + 1].copy(),
                "omega": fl[:, lay[pb.BodyFields.ANGULAR_VELOCITY][0]].copy()}

    def contacts(self, space, dt: float) -> dict:
        """Every touching pair: grain index a and its partner (a grain index, or WALL/PLATE/LID),
        the force on a from the partner (impulse of the last step / dt), contact point, and overlap."""
        buf = self._abuf
        buf.clear()
        pb.get_space_arbiters(space, self._afields, buf)
        ints = np.frombuffer(buf.int_buf(), dtype=np.uintp).astype(np.int64)
        lay = self._alayout
        ni = lay.int_stride
        n = len(ints) // ni if ni else 0
        ints = ints.reshape(n, ni)
        fl = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(n, lay.float_stride)
        ida = ints[:, lay[pb.ArbiterFields.BODY_A_ID][0]]
        idb = ints[:, lay[pb.ArbiterFields.BODY_B_ID][0]]
        count = ints[:, lay[pb.ArbiterFields.CONTACT_COUNT][0]]
        a, b = self._map_ids(ida), self._map_ids(idb)
        j0 = lay[pb.ArbiterFields.TOTAL_IMPULSE][0]
        pa = lay[pb.ArbiterFields.POINT_A_1][0]
        pbb = lay[pb.ArbiterFields.POINT_B_1][0]
        d0 = lay[pb.ArbiterFields.DISTANCE_1][0]
        # total_impulse is the impulse applied to body A (checked in tests/test_dem.py
        # against the weight of a resting grain); force on A = -impulse_on_B.
        fx = fl[:, j0] / dt
        fy = fl[:, j0 + 1] / dt
        cx = 0.5 * (fl[:, pa] + fl[:, pbb])
        cy = 0.5 * (fl[:, pa + 1] + fl[:, pbb + 1])
        overlap = -fl[:, d0]
        live = count > 0
        # Make "a" always a grain: swap where only b is a grain.
        swap = (a < 0) & (b >= 0)
        a2 = np.where(swap, b, a)
        b2 = np.where(swap, a, b)
        fx = np.where(swap, -fx, fx)
        fy = np.where(swap, -fy, fy)
        keep = np.nonzero(live & (a2 >= 0))[0]
        # Chipmunk's arbiter set is keyed by pointers, so its order differs between
        # identical runs: sort canonically for deterministic output.
        keep = keep[np.lexsort((cy[keep], cx[keep], b2[keep], a2[keep]))]
        return {"a": a2[keep].astype(np.int32), "partner": b2[keep].astype(np.int32),
                "fx": fx[keep], "fy": fy[keep], "cx": cx[keep], "cy": cy[keep],
                "overlap": overlap[keep]}
