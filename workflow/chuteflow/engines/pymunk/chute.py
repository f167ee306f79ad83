"""The Chute: grains between two rows of wall rods, a bottom plate and optionally a lid, in a
pymunk space; stepping, the lid and plate drives, and its checkpoint form."""
from __future__ import annotations

import math

import numpy as np
import pymunk

from ...core.scene import shape_friction
from . import geometry
from .export import BatchExport
from .params import HASH_CELL, HASH_CELLS_PER_GRAIN, Numerics, Physics


class Chute:
    """Grains between two rows of touching wall rods, a bottom plate, optionally a lid."""

    engine = "pymunk"   # run-file attribute (the LAMMPS engine: chuteflow.engines.lammps)

    def __init__(self, half_width: float, radius: np.ndarray, x: np.ndarray, y: np.ndarray,
                 gravity: tuple[float, float], physics: Physics, numerics: Numerics,
                 wall_x_range: tuple[float, float], plate_x: float,
                 rotation_blocked: bool = False, lid_x: float | None = None,
                 lid_force: float = 0.0, angle=None, velocity=None, damping: float = 1.0):
        # what rebuilds this chute from a checkpoint (with the grains' state of that time)
        self._build = {"half_width": half_width, "radius": radius, "gravity": gravity,
                       "physics": physics, "numerics": numerics, "wall_x_range": wall_x_range,
                       "rotation_blocked": rotation_blocked, "damping": damping}
        self.b = float(half_width)
        self.radius = np.asarray(radius, float)
        self.n = len(self.radius)
        self.mass = math.pi * self.radius ** 2
        self.physics, self.numerics = physics, numerics
        s = self.space = pymunk.Space(threaded=numerics.threads > 1)
        s.gravity = gravity
        s.iterations = numerics.iterations
        s.collision_slop = numerics.collision_slop
        s.collision_bias = numerics.collision_bias
        s.damping = damping  # fraction of velocity kept per time unit (1: none)
        s.collision_persistence = numerics.collision_persistence
        self._apply_speed_settings()
        # pymunk multiplies the two shapes' values: grains carry sqrt(mu), the rest
        # mu_contact / sqrt(mu) (scene.shape_friction)
        self._f_grain = math.sqrt(physics.friction)
        self._e_grain = math.sqrt(physics.restitution)
        self.wall_x_range = geometry.add_walls(
            s, self.b, wall_x_range, shape_friction(physics.wall_friction, self._f_grain),
            self._e_grain, physics.wall_kind, physics.rod_diameter, physics.rod_spacing)
        self.plate = geometry.add_plate(
            s, self.b, plate_x, shape_friction(physics.plate_friction, self._f_grain),
            self._e_grain)
        self.lid = (geometry.add_lid(s, self.b, lid_x, lid_force) if lid_x is not None
                    else None)
        self.bodies = geometry.add_grains(s, self.radius, self.mass, x, y, self._f_grain,
                                          self._e_grain, rotation_blocked,
                                          numerics.spatial_order, angle, velocity)
        self._export = BatchExport(self.bodies, s.static_body.id, self.plate.id,
                                   self.lid.id if self.lid is not None else None)
        self.time = 0.0

    def _apply_speed_settings(self) -> None:
        """Spatial index and solver threads: neither pickles with a pymunk space, so they
        are set here at creation and again when a checkpoint is restored."""
        if self.numerics.uses_hash(self.n):
            self.space.use_spatial_hash(HASH_CELL, HASH_CELLS_PER_GRAIN * self.n)
        if self.numerics.threads > 1:
            self.space.threads = self.numerics.threads

    # --- checkpoints -------------------------------------------------------------
    # A checkpoint keeps the grains' state arrays and the plate and lid, and rebuilds the
    # chute from them: pickling the pymunk space itself took 10-19 s per window at 4,771
    # grains (6% of a 2b = 44 run).  Lost on the way: Chipmunk's cached contact
    # impulses (its warm start), rebuilt within a few steps; a resumed run was already only
    # statistically equivalent to an uninterrupted one (Chipmunk rebuilds its contact graph).
    def __getstate__(self) -> dict:
        lid = None if self.lid is None else {
            "x": float(self.lid.position.x), "vx": float(self.lid.velocity.x),
            "force": float(self.lid.velocity_func.accel) * float(self.lid.mass)}
        return {"build": self._build, "grains": self.state(), "lid": lid, "time": self.time,
                "plate": (float(self.plate.position.x), float(self.plate.velocity.x))}

    def __setstate__(self, state: dict) -> None:
        g, lid = state["grains"], state["lid"]
        self.__init__(**state["build"], x=g["x"], y=g["y"], angle=g["angle"],
                      velocity=(g["vx"], g["vy"]), plate_x=state["plate"][0],
                      lid_x=None if lid is None else lid["x"],
                      lid_force=0.0 if lid is None else lid["force"])
        if not state["build"]["rotation_blocked"]:
            for body, w in zip(self.bodies, g["omega"], strict=True):
                body.angular_velocity = float(w)
        self.set_plate_velocity(state["plate"][1])
        if lid is not None:
            self.lid.velocity = (lid["vx"], 0.0)
        self.time = state["time"]

    # --- stepping -------------------------------------------------------------
    def step(self, nsteps: int) -> None:
        step, dt = self.space.step, self.numerics.dt
        for _ in range(nsteps):
            step(dt)
        self.time += nsteps * dt

    def step_keep_last(self, nsteps: int) -> np.ndarray:
        """step(nsteps), returning the grains' x velocities before the last step (the same
        steps: a run is unchanged), so that a momentum change matches the last step's
        contact impulses."""
        step, dt = self.space.step, self.numerics.dt
        for _ in range(nsteps - 1):
            step(dt)
        vx_before = self.state()["vx"]
        step(dt)
        self.time += nsteps * dt
        return vx_before

    # --- bulk extraction (chuteflow.engines.pymunk.export) -----------------------------------
    def state(self) -> dict:
        """Positions, angles, velocities and spins of all grains, in grain order."""
        return self._export.state(self.space)

    def contacts(self) -> dict:
        """Every touching pair: grain index a and its partner (a grain index, or WALL/PLATE/LID),
        the force on a from the partner (impulse of the last step / dt), contact point, and overlap."""
        return self._export.contacts(self.space, self.numerics.dt)

    def set_lid_force(self, force: float) -> None:
        """Change the constant force pressing the lid down the channel (lid servo)."""
        self.lid.velocity_func.accel = float(force) / float(self.lid.mass)

    def set_plate_velocity(self, v: float) -> None:
        self.plate.velocity = (float(v), 0.0)

    @property
    def plate_x(self) -> float:
        return float(self.plate.position.x)

    @property
    def lid_x(self) -> float | None:
        return None if self.lid is None else float(self.lid.position.x)
