"""The chute's bodies in a pymunk space: the two rows of wall rods, the kinematic plate, the
lid and the grains, with the collision filters that keep rods, plate and lid apart."""
from __future__ import annotations

import math

import numpy as np
import pymunk

from ...core.scene import wall_rod_positions

CAT_GRAIN, CAT_WALL, CAT_PLATE, CAT_LID = 0b0001, 0b0010, 0b0100, 0b1000


class LidDrive:
    """Velocity update of the lid: a constant push `accel` along x, no motion across.
    A module-level callable (not a closure) so that a space holding it can be pickled
    for checkpoints."""

    def __init__(self, accel: float):
        self.accel = float(accel)

    def __call__(self, body, _gravity, damping, dt):
        pymunk.Body.update_velocity(body, (self.accel, 0.0), damping, dt)
        body.velocity = (body.velocity.x, 0.0)


def creation_order(x: np.ndarray, y: np.ndarray, spatial: bool) -> np.ndarray:
    """The order in which grains become pymunk bodies.  Chipmunk allocates each body and
    shape on its own and solves contacts in the order its broad phase finds them, which
    follows creation; creating grains row by row along the channel (rows 1 d thick, across
    the bin within a row) keeps neighbours near in memory, so the solver's sweeps stay in
    cache (x1.3-1.4 at 5,000-19,000 grains with the spatial hash; studies/speed).  Results are
    statistically, not bitwise, the same as in grain order: the solver order changes."""
    if not spatial:
        return np.arange(len(x))
    return np.lexsort((np.asarray(y), np.floor(np.asarray(x))))


def add_walls(space: pymunk.Space, half_width: float, wall_x_range, friction: float,
              elasticity: float, kind: str = "rods", rod_diameter: float = 1.0,
              rod_spacing: float = 1.0) -> tuple[float, float]:
    """The two walls, inner edges at y = -b and +b: static rods (diameter, spacing along
    x) or flat segments; returns the x range they span."""
    wall_filter = pymunk.ShapeFilter(categories=CAT_WALL,
                                     mask=pymunk.ShapeFilter.ALL_MASKS() ^ (CAT_LID | CAT_PLATE))
    xs, yc = wall_rod_positions(half_width, *wall_x_range, rod_diameter, rod_spacing)
    for sign in (-1.0, 1.0):
        if kind == "flat":
            shapes = [pymunk.Segment(space.static_body, (float(xs[0]), sign * half_width),
                                     (float(xs[-1]), sign * half_width), 0.0)]
        else:
            shapes = [pymunk.Circle(space.static_body, 0.5 * rod_diameter,
                                    (float(xr), sign * yc)) for xr in xs]
        for c in shapes:
            c.friction, c.elasticity, c.filter = friction, elasticity, wall_filter
            space.add(c)
    return float(xs[0]), float(xs[-1])


def add_plate(space: pymunk.Space, half_width: float, plate_x: float, friction: float,
              elasticity: float) -> pymunk.Body:
    """Kinematic flat plate spanning the gap (it does not touch the rods)."""
    plate = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    plate.position = (float(plate_x), 0.0)
    seg = pymunk.Segment(plate, (0.0, -half_width - 0.5), (0.0, half_width + 0.5), 0.0)
    seg.friction, seg.elasticity = friction, elasticity
    seg.filter = pymunk.ShapeFilter(categories=CAT_PLATE,
                                    mask=pymunk.ShapeFilter.ALL_MASKS() ^ CAT_WALL)
    space.add(plate, seg)
    return plate


def add_lid(space: pymunk.Space, half_width: float, lid_x: float,
            lid_force: float) -> pymunk.Body:
    """Frictionless lid pressed down the channel by a constant force, free to move
    only along x (it carries the saturated Janssen stress; Chute.set_lid_force)."""
    lid_mass = 2.0 * half_width * 0.8  # about one layer of grains
    lid = pymunk.Body(lid_mass, math.inf)
    lid.position = (float(lid_x), 0.0)
    lid.velocity_func = LidDrive(lid_force / lid_mass)
    lseg = pymunk.Segment(lid, (0.0, -half_width - 0.5), (0.0, half_width + 0.5), 0.0)
    lseg.friction, lseg.elasticity = 0.0, 0.0
    lseg.filter = pymunk.ShapeFilter(categories=CAT_LID,
                                     mask=pymunk.ShapeFilter.ALL_MASKS() ^ CAT_WALL)
    space.add(lid, lseg)
    return lid


def add_grains(space: pymunk.Space, radius: np.ndarray, mass: np.ndarray, x, y,
               friction: float, elasticity: float, rotation_blocked: bool, spatial_order: bool,
               angle=None, velocity=None) -> list:
    """Solid disks (inertia m r^2 / 2), or rotation blocked; returns the bodies in grain
    order, whatever the creation order."""
    gfilter = pymunk.ShapeFilter(categories=CAT_GRAIN)
    bodies = [None] * len(radius)
    for i in creation_order(x, y, spatial_order):
        r, m = float(radius[i]), float(mass[i])
        body = pymunk.Body(m, math.inf if rotation_blocked else 0.5 * m * r * r)
        body.position = (float(x[i]), float(y[i]))
        if angle is not None:
            body.angle = float(angle[i])
        if velocity is not None:
            body.velocity = (float(velocity[0][i]), float(velocity[1][i]))
        c = pymunk.Circle(body, r)
        c.friction, c.elasticity, c.filter = friction, elasticity, gfilter
        space.add(body, c)
        bodies[i] = body
    return bodies
