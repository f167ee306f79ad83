"""The pymunk engine shared by the pack and simulate stages.

Units: lengths in mean grain diameter d, time in sqrt(d/g), grain (2D) density 1,
so a grain of radius r has mass pi r^2 and gravity has magnitude 1.

Contacts in pymunk (Chipmunk2D) are rigid with an iterative impulse solver;
overlap is corrected by a bias velocity once it exceeds `collision_slop`.  The
contact friction (and restitution) is the product of the two shapes' values,
see `scene.shape_friction`.

One idea a module: `params` (Numerics; the physics, partner codes and DEMError are every
engine's, chuteflow.engines.contract), `geometry` (the rods, plate, lid and grains as pymunk
bodies), `export` (grain states and contacts in bulk through pymunk.batch), `chute` (the
Chute: build, step, its checkpoint form); the guards are every engine's (engines.guards).
"""
from __future__ import annotations

from ..guards import check_state, check_sustained_overlap
from .chute import Chute
from .geometry import LidDrive, creation_order
from .params import HASH_CELL, HASH_CELLS_PER_GRAIN, LID, PLATE, WALL, DEMError, Numerics, Physics

__all__ = ["HASH_CELL", "HASH_CELLS_PER_GRAIN", "LID", "PLATE", "WALL", "Chute", "DEMError",
           "LidDrive", "Numerics", "Physics", "check_state", "check_sustained_overlap", "creation_order"]


def numerics(simulate: dict) -> Numerics:
    """This engine's numerics from the config's `simulate` section."""
    return Numerics.from_params(simulate["numerics"])
