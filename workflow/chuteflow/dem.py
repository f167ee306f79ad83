"""The pymunk engine shared by the pack and simulate stages.

Units: lengths in mean grain diameter d, time in sqrt(d/g), grain (2D) density 1,
so a grain of radius r has mass pi r^2 and gravity has magnitude 1.

Contacts in pymunk (Chipmunk2D) are rigid with an iterative impulse solver;
overlap is corrected by a bias velocity once it exceeds `collision_slop`.  The
contact friction (and restitution) is the product of the two shapes' values,
see `scene.shape_friction`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk
import pymunk.batch as pb

from .scene import shape_friction, wall_rod_positions

# Codes for non-grain partners in contact records.
WALL, PLATE, LID = -1, -2, -3

_CAT_GRAIN, _CAT_WALL, _CAT_PLATE, _CAT_LID = 0b0001, 0b0010, 0b0100, 0b1000


class DEMError(RuntimeError):
    """A run that blew up or produced nonsense; the message names scene and time."""


@dataclass(frozen=True)
class Physics:
    friction: float          # grain-grain contact friction coefficient
    wall_friction: float     # grain-wall-rod contact friction coefficient
    plate_friction: float    # grain-bottom-plate contact friction coefficient
    restitution: float = 0.0

    @classmethod
    def from_params(cls, p: dict) -> "Physics":
        return cls(friction=math.tan(math.radians(p["friction_angle_deg"])),
                   wall_friction=math.tan(math.radians(p["wall_friction_angle_deg"])),
                   plate_friction=math.tan(math.radians(p["plate_friction_angle_deg"])),
                   restitution=float(p["restitution"]))


# Chipmunk's spatial hash: cell side (d) and table cells per grain.  The cell is 1.5 d
# (the largest grain is 1.2 d) and 4 cells per grain: the fastest of 1.0-2.0 d and
# 1-16 cells per grain at 19,000 grains (studies/speed/dem_speed.py, issue 14).
HASH_CELL, HASH_CELLS_PER_GRAIN = 1.5, 4


@dataclass(frozen=True)
class Numerics:
    dt: float
    iterations: int
    collision_slop: float    # overlap (in d) tolerated before correction
    collision_bias: float    # fraction of overlap left uncorrected after one time unit
    # Speed only (issue 14); the defaults here are the old behaviour, the config sets them.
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
    cache (x1.3-1.4 at 5,000-19,000 grains with the spatial hash, issue 14).  Results are
    statistically, not bitwise, the same as in grain order: the solver order changes."""
    if not spatial:
        return np.arange(len(x))
    return np.lexsort((np.asarray(y), np.floor(np.asarray(x))))


class Chute:
    """Grains between two rows of touching wall rods, a bottom plate, optionally a lid."""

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
        self._add_walls(wall_x_range)
        self._add_plate(plate_x)
        self.lid = self._add_lid(lid_x, lid_force) if lid_x is not None else None
        self._add_grains(x, y, rotation_blocked, angle, velocity)
        self._index_bodies()
        self.time = 0.0

    def _apply_speed_settings(self) -> None:
        """Spatial index and solver threads: neither pickles with a pymunk space, so they
        are set here at creation and again when a checkpoint is restored."""
        if self.numerics.uses_hash(self.n):
            self.space.use_spatial_hash(HASH_CELL, HASH_CELLS_PER_GRAIN * self.n)
        if self.numerics.threads > 1:
            self.space.threads = self.numerics.threads

    def _add_walls(self, wall_x_range) -> None:
        """Static rods of diameter 1 at y = -(b + 1/2) and +(b + 1/2), touching."""
        xs, yc = wall_rod_positions(self.b, *wall_x_range)
        f_wall = shape_friction(self.physics.wall_friction, self._f_grain)
        wall_filter = pymunk.ShapeFilter(categories=_CAT_WALL,
                                         mask=pymunk.ShapeFilter.ALL_MASKS() ^ (_CAT_LID | _CAT_PLATE))
        s = self.space
        for sign in (-1.0, 1.0):
            for xr in xs:
                c = pymunk.Circle(s.static_body, 0.5, (float(xr), sign * yc))
                c.friction, c.elasticity, c.filter = f_wall, self._e_grain, wall_filter
                s.add(c)
        self.wall_x_range = (float(xs[0]), float(xs[-1]))

    def _add_plate(self, plate_x: float) -> None:
        """Kinematic flat plate spanning the gap (it does not touch the rods)."""
        self.plate = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.plate.position = (float(plate_x), 0.0)
        seg = pymunk.Segment(self.plate, (0.0, -self.b - 0.5), (0.0, self.b + 0.5), 0.0)
        seg.friction = shape_friction(self.physics.plate_friction, self._f_grain)
        seg.elasticity = self._e_grain
        seg.filter = pymunk.ShapeFilter(categories=_CAT_PLATE,
                                        mask=pymunk.ShapeFilter.ALL_MASKS() ^ _CAT_WALL)
        self.space.add(self.plate, seg)

    def _add_lid(self, lid_x: float, lid_force: float) -> pymunk.Body:
        """Frictionless lid pressed down the channel by a constant force, free to move
        only along x (it carries the saturated Janssen stress; see set_lid_force)."""
        lid_mass = 2.0 * self.b * 0.8  # about one layer of grains
        lid = pymunk.Body(lid_mass, math.inf)
        lid.position = (float(lid_x), 0.0)
        lid.velocity_func = LidDrive(lid_force / lid_mass)
        lseg = pymunk.Segment(lid, (0.0, -self.b - 0.5), (0.0, self.b + 0.5), 0.0)
        lseg.friction, lseg.elasticity = 0.0, 0.0
        lseg.filter = pymunk.ShapeFilter(categories=_CAT_LID,
                                         mask=pymunk.ShapeFilter.ALL_MASKS() ^ _CAT_WALL)
        self.space.add(lid, lseg)
        return lid

    def _add_grains(self, x, y, rotation_blocked: bool, angle, velocity) -> None:
        """Solid disks (inertia m r^2 / 2), or rotation blocked."""
        gfilter = pymunk.ShapeFilter(categories=_CAT_GRAIN)
        self.bodies = [None] * self.n
        for i in creation_order(x, y, self.numerics.spatial_order):
            r, m = float(self.radius[i]), float(self.mass[i])
            body = pymunk.Body(m, math.inf if rotation_blocked else 0.5 * m * r * r)
            body.position = (float(x[i]), float(y[i]))
            if angle is not None:
                body.angle = float(angle[i])
            if velocity is not None:
                body.velocity = (float(velocity[0][i]), float(velocity[1][i]))
            c = pymunk.Circle(body, r)
            c.friction, c.elasticity, c.filter = self._f_grain, self._e_grain, gfilter
            self.space.add(body, c)
            self.bodies[i] = body   # grain order, whatever the creation order

    def _index_bodies(self) -> None:
        """Map pymunk body ids to our indices once; batch output is in native order."""
        ids = np.array([bd.id for bd in self.bodies], dtype=np.int64)
        self._id_sorted = np.sort(ids)
        self._id_to_index = np.argsort(ids)
        self._static_id = self.space.static_body.id
        self._plate_id = self.plate.id
        self._lid_id = self.lid.id if self.lid is not None else None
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

    # --- checkpoints -------------------------------------------------------------
    # A checkpoint keeps the grains' state arrays and the plate and lid, and rebuilds the
    # chute from them: pickling the pymunk space itself took 10-19 s per window at 4,771
    # grains (6% of a 2b = 44 run; issue 14).  Lost on the way: Chipmunk's cached contact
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

    # --- bulk extraction (pymunk.batch; no per-body Python loops) ---------------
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

    def state(self) -> dict:
        """Positions, angles, velocities and spins of all grains, in grain order."""
        buf = self._bbuf
        buf.clear()
        pb.get_space_bodies(self.space, self._bfields, buf)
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

    def contacts(self) -> dict:
        """Every touching pair: grain index a and its partner (a grain index, or WALL/PLATE/LID),
        the force on a from the partner (impulse of the last step / dt), contact point, and overlap."""
        buf = self._abuf
        buf.clear()
        pb.get_space_arbiters(self.space, self._afields, buf)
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
        fx = fl[:, j0] / self.numerics.dt
        fy = fl[:, j0 + 1] / self.numerics.dt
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


def check_state(st: dict, contacts: dict, chute: Chute, where: str, overlap_max: float,
                ke_max: float, x_top: float | None = None) -> dict:
    """Guards against blow-up and nonsense; returns diagnostics or raises DEMError."""
    x, y = st["x"], st["y"]
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))
            and np.all(np.isfinite(st["vx"])) and np.all(np.isfinite(st["vy"]))):
        raise DEMError(f"{where}: non-finite grain position or velocity (blow-up)")
    ke = 0.5 * chute.mass * (st["vx"] ** 2 + st["vy"] ** 2)
    ke_mean = float(ke.mean())
    if ke_mean > ke_max:
        raise DEMError(f"{where}: kinetic energy per grain {ke_mean:.3g} m g d exceeds "
                       f"the guard ke_max = {ke_max:g} (blow-up)")
    ov = contacts["overlap"]
    ov_rel = ov / (2 * chute.radius[contacts["a"]]) if len(ov) else np.zeros(0)
    ov_max = float(ov_rel.max()) if len(ov_rel) else 0.0
    if ov_max > overlap_max:
        raise DEMError(f"{where}: grain overlap {ov_max:.3g} of a diameter exceeds the guard "
                       f"overlap_max = {overlap_max:g} (contacts too soft: smaller dt, more "
                       "iterations or smaller collision_slop)")
    b = chute.b
    outside = (np.abs(y) > b + 0.5) | (x > chute.plate_x + 0.5)
    if x_top is not None:
        outside |= x < x_top - 0.5
    if np.any(outside):
        i = int(np.nonzero(outside)[0][0])
        raise DEMError(f"{where}: {int(outside.sum())} grain(s) left the channel "
                       f"(e.g. grain {i} at x={x[i]:.2f}, y={y[i]:.2f}; walls at y=+-{b:g}, "
                       f"plate at x={chute.plate_x:.2f})")
    return {"ke_mean": ke_mean, "overlap_max": ov_max,
            "overlap_mean": float(np.clip(ov_rel, 0, None).mean()) if len(ov_rel) else 0.0,
            "n_contacts": int(len(ov))}
