"""What every engine shares: the contact physics of a chute, the codes of non-grain contact
partners, the error a run that blew up raises, and the interface of a chute."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

# Codes for non-grain partners in contact records.
WALL, PLATE, LID = -1, -2, -3


class DEMError(RuntimeError):
    """A run that blew up or produced nonsense; the message names scene and time."""


@dataclass(frozen=True)
class Physics:
    friction: float          # grain-grain contact friction coefficient
    wall_friction: float     # grain-wall-rod contact friction coefficient
    plate_friction: float    # grain-bottom-plate contact friction coefficient
    restitution: float = 0.0
    # the walls' geometry (physics.wall): rows of rods of this diameter, centres this far
    # apart along the flow (touching when equal), or flat frictional walls at y = -b, +b
    wall_kind: str = "rods"
    rod_diameter: float = 1.0
    rod_spacing: float = 1.0

    @classmethod
    def from_params(cls, p: dict) -> "Physics":
        wall = p.get("wall") or {}
        d_rod = float(wall.get("rod_diameter", 1.0))
        return cls(friction=math.tan(math.radians(p["friction_angle_deg"])),
                   wall_friction=math.tan(math.radians(p["wall_friction_angle_deg"])),
                   plate_friction=math.tan(math.radians(p["plate_friction_angle_deg"])),
                   restitution=float(p["restitution"]),
                   wall_kind=str(wall.get("kind", "rods")), rod_diameter=d_rod,
                   rod_spacing=float(wall.get("rod_spacing") or d_rod))


class Chute(Protocol):
    """What the driver, the pack stage and the guards use of an engine's chute (pymunk's
    `engines.pymunk.Chute`, LAMMPS' `engines.lammps.LammpsChute`): grains of `radius` and
    `mass` between walls at y = -b, +b, a plate at `plate_x`, a lid at `lid_x` (or none);
    `state()` gives the grains' positions and velocities, `contacts()` the contact records
    (partners coded as above), both as dicts of arrays of the same keys in every engine."""
    radius: np.ndarray
    mass: np.ndarray
    b: float

    def step(self, nsteps: int) -> None: ...

    def step_keep_last(self, nsteps: int) -> np.ndarray: ...

    def state(self) -> dict: ...

    def contacts(self) -> dict: ...

    def set_lid_force(self, force: float) -> None: ...

    def set_plate_velocity(self, v: float) -> None: ...

    @property
    def plate_x(self) -> float: ...

    @property
    def lid_x(self) -> float | None: ...
