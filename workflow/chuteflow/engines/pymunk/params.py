"""pymunk's numerics of a chute; the contact physics and partner codes are every engine's
(engines.contract)."""
from __future__ import annotations

from dataclasses import dataclass

from ..contract import LID, PLATE, WALL, DEMError, Physics  # noqa: F401 - this engine's interface

# Chipmunk's spatial hash: cell side (d) and table cells per grain.  The cell is 1.5 d
# (the largest grain is 1.2 d) and 4 cells per grain: the fastest of 1.0-2.0 d and
# 1-16 cells per grain at 19,000 grains (studies/speed).
HASH_CELL, HASH_CELLS_PER_GRAIN = 1.5, 4


@dataclass(frozen=True)
class Numerics:
    dt: float
    iterations: int
    collision_slop: float    # overlap (in d) tolerated before correction
    collision_bias: float    # fraction of overlap left uncorrected after one time unit
    # Speed only (studies/speed); the defaults here are the old behaviour, the config sets them.
    spatial_order: bool = False        # create grain bodies in order along the channel
    spatial_hash_above: int | None = None  # grains above which the spatial hash is used
    threads: int = 1                   # Chipmunk's threaded solver for one large run
    # Steps Chipmunk keeps a separated contact's arbiter (its default 3).  A contact that
    # re-forms within them revives its arbiter as a "first contact": the old accumulated
    # impulse is copied in but not applied, so the reported impulse is not the applied one
    # and the solver's clamp (accumulated normal impulse >= 0) lets the step apply an
    # attractive impulse.  1: a separated contact is dropped at once (column.py, budget).
    collision_persistence: int = 3

    @classmethod
    def from_params(cls, p: dict) -> "Numerics":
        above = p["spatial_hash_above"]
        return cls(dt=float(p["dt"]), iterations=int(p["iterations"]),
                   collision_slop=float(p["collision_slop"]),
                   collision_bias=float(p["collision_bias"]),
                   spatial_order=bool(p["spatial_order"]),
                   spatial_hash_above=None if above is None else int(above),
                   threads=int(p["threads"]),
                   collision_persistence=int(p.get("collision_persistence", 3)))

    def uses_hash(self, n_grains: int) -> bool:
        return self.spatial_hash_above is not None and n_grains > self.spatial_hash_above
