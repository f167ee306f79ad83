"""LammpsChute: the pymunk Chute's interface (chuteflow.engines.pymunk.Chute) on a LAMMPS instance."""
from __future__ import annotations

import contextlib
import math

import numpy as np

from ..contract import DEMError, Physics
from . import export, parallel, script
from .library import commands, instance, load
from .params import LammpsNumerics


def wall_geometry(physics: Physics) -> dict:
    """The walls' geometry of `physics` as script.wall_rows takes it."""
    return {"kind": physics.wall_kind, "rod_diameter": physics.rod_diameter,
            "rod_spacing": physics.rod_spacing}


class LammpsChute:
    """Grains between two rows of touching wall rods, a bottom plate, optionally a lid, in
    one LAMMPS instance (GRANULAR: gran/hooke/history): serial, or spread over
    `numerics.ranks` MPI ranks, each of which then builds and drives the same chute
    (chuteflow.engines.lammps.parallel: every array it returns is the whole one, on every rank)."""

    engine = "lammps"

    def __init__(self, half_width: float, radius: np.ndarray, x: np.ndarray, y: np.ndarray,
                 gravity: tuple[float, float], physics: Physics, numerics: LammpsNumerics,
                 wall_x_range: tuple[float, float], plate_x: float,
                 rotation_blocked: bool = False, lid_x: float | None = None,
                 lid_force: float = 0.0, angle=None, velocity=None, omega=None):
        self._build = {"half_width": half_width, "radius": radius, "gravity": gravity,
                       "physics": physics, "numerics": numerics, "wall_x_range": wall_x_range,
                       "rotation_blocked": rotation_blocked}
        self.b = float(half_width)
        self.radius = np.asarray(radius, float)
        self.n = len(self.radius)
        self.mass = math.pi * self.radius ** 2
        self.physics, self.numerics = physics, numerics
        self.steps_per_contact = numerics.check(float(self.radius.min()))
        self._lammps = load()
        self._comm = parallel.world(numerics.ranks) if numerics.ranks > 1 else None
        self.lmp = instance(self._lammps, self._comm)
        self.time, self._plate_v = 0.0, 0.0
        self._setup_needed = True
        self.wall_x_range = tuple(float(v) for v in wall_x_range)
        x, y = np.asarray(x, float), np.asarray(y, float)
        bod = script.bodies(self.b, wall_x_range, plate_x, lid_x, wall_geometry(physics))
        self.n_lid = int(np.sum(bod["type"] == script.LID_T))
        self.lid = self.n_lid if lid_x is not None else None   # driver: `chute.lid is not None`
        self._lid_force = float(lid_force)
        x_lo = min(float(wall_x_range[0]), float(np.min(x)) - 1.0,
                   lid_x - 1.0 if lid_x is not None else math.inf) - 2.0
        x_hi = max(float(wall_x_range[1]), plate_x + 1.0) + 2.0
        self._commands(script.box_commands(x_lo, x_hi, self.b + 2.0))
        self._create(x, y, bod)
        self._commands(self._input_commands(physics, numerics, gravity, rotation_blocked))
        self._set_grain_motion(velocity, omega)
        self._angle = (np.zeros(self.n) if angle is None else np.asarray(angle, float).copy())
        self._omega_prev = self._grain_array("omega")[:, 2].copy()

    # --- building ------------------------------------------------------------------
    def _commands(self, cmds: list[str]) -> None:
        commands(self.lmp, cmds)

    def _create(self, x, y, bod: dict) -> None:
        """Grains (ids 1..n in grain order) then rods, plate and lid, with their radii."""
        n_all = self.n + len(bod["x"])
        xs = np.concatenate([x, bod["x"]])
        ys = np.concatenate([y, bod["y"]])
        types = np.concatenate([np.full(self.n, script.GRAIN, np.int32), bod["type"]])
        pos = np.column_stack([xs, ys, np.zeros(n_all)]).ravel()
        # on several ranks every rank passes all atoms and keeps those in its own slab
        self.lmp.create_atoms(n_all, list(range(1, n_all + 1)), types.tolist(), pos.tolist())
        if int(self.lmp.get_natoms()) != n_all:
            raise DEMError(f"LAMMPS created {int(self.lmp.get_natoms())} of {n_all} atoms")
        if self._comm is not None:
            owned = self._comm.allgather(int(self.lmp.extract_global("nlocal")))
            if min(owned) == 0:
                raise ValueError(f"simulate.lammps.ranks = {self._comm.size} cuts the "
                                 f"{2 * self.b:g} d channel into slabs of which some hold "
                                 f"no atom (atoms per rank {owned}): use fewer ranks")
        self.n_atoms = n_all
        self.radius_by_id = np.concatenate([[0.0], self.radius, 0.5 * bod["diameter"]])
        self._types_by_id = np.concatenate([[0], types])
        self.codes = export.partner_codes(types)
        ids = self._ids()
        self._atom("radius")[:] = self.radius_by_id[ids]

    def _input_commands(self, physics: Physics, numerics: LammpsNumerics, gravity,
                        rotation_blocked: bool) -> list[str]:
        friction = {"grain": physics.friction, "wall": physics.wall_friction,
                    "plate": physics.plate_friction, "lid": 0.0}
        rod_d = script.FLAT_D if physics.wall_kind == "flat" else physics.rod_diameter
        return (script.material_commands(self.n_lid, self.b, rotation_blocked, rod_d)
                + script.pair_commands(friction, numerics.kn, numerics.kt_ratio * numerics.kn,
                                       numerics.gamma_n)
                + script.neighbor_commands(numerics.skin)
                + script.fix_commands(gravity, self.n_lid, self._lid_force, rotation_blocked,
                                      numerics.dt)
                + [script.plate_move_command(0.0)])

    def _set_grain_motion(self, velocity, omega) -> None:
        ids = self._ids()
        grain = ids <= self.n
        if velocity is not None:
            v = self._atom("v")
            v[grain, 0] = np.asarray(velocity[0], float)[ids[grain] - 1]
            v[grain, 1] = np.asarray(velocity[1], float)[ids[grain] - 1]
        if omega is not None and not self._build["rotation_blocked"]:
            w = self._atom("omega")
            w[grain, 2] = np.asarray(omega, float)[ids[grain] - 1]

    # --- per-atom arrays ------------------------------------------------------------
    def _atom(self, name: str) -> np.ndarray:
        """This rank's own atoms' rows of a per-atom array (a view: writes reach LAMMPS).
        The wrapper's arrays also hold the ghost atoms' rows, copies of other ranks' atoms
        (none on one rank), for some properties."""
        return self.lmp.numpy.extract_atom(name)[:self.lmp.extract_global("nlocal")]

    def _ids(self) -> np.ndarray:
        return np.asarray(self._atom("id"), np.int64)

    def _by_id(self, name: str) -> np.ndarray:
        """A per-atom array in id order (row 0 unused); LAMMPS sorts its atoms in memory.
        On several ranks, the rows of all ranks (each rank holds its own atoms only)."""
        ids, vals = self._ids(), np.asarray(self._atom(name))
        if self._comm is not None:
            ids, vals = parallel.rows(self._comm, ids), parallel.rows(self._comm, vals)
            if len(ids) != self.n_atoms:   # every atom on exactly one rank
                raise DEMError(f"LAMMPS at t = {self.time:.2f}: the ranks own {len(ids)} "
                               f"atoms, not {self.n_atoms}")
        return export.by_id(ids, vals, self.n_atoms)

    def _grain_array(self, name: str) -> np.ndarray:
        return self._by_id(name)[1:self.n + 1]

    # --- checkpoints -------------------------------------------------------------------
    # Rebuilt from the grains' state arrays, plate and lid, as the pymunk Chute.  Lost on the
    # way: the tangential springs of the contacts (fix neigh/history), rebuilt from zero at
    # once; a resumed run is statistically, not bitwise, the uninterrupted one.
    def __getstate__(self) -> dict:
        lid = None if self.lid is None else {"x": self.lid_x, "vx": self._lid_vx(),
                                             "force": self._lid_force}
        return {"build": self._build, "grains": self.state(), "lid": lid, "time": self.time,
                "plate": (self.plate_x, self._plate_v)}

    def __setstate__(self, state: dict) -> None:
        g, lid = state["grains"], state["lid"]
        self.__init__(**state["build"], x=g["x"], y=g["y"], angle=g["angle"],
                      velocity=(g["vx"], g["vy"]), omega=g["omega"],
                      plate_x=state["plate"][0], lid_x=None if lid is None else lid["x"],
                      lid_force=0.0 if lid is None else lid["force"])
        self.set_plate_velocity(state["plate"][1])
        if lid is not None:
            v, types = self._atom("v"), self._types_local()
            v[types == script.LID_T, 0] = lid["vx"]
        self.time = state["time"]

    def _types_local(self) -> np.ndarray:
        return np.asarray(self._atom("type"))

    def _lid_vx(self) -> float:
        if self._comm is not None:
            return float(self._by_id("v")[self._types_by_id == script.LID_T, 0].mean())
        v = np.asarray(self._atom("v"))
        return float(v[self._types_local() == script.LID_T, 0].mean())

    def close(self) -> None:
        if getattr(self, "lmp", None) is not None:
            self.lmp.close()
            self.lmp = None

    def __del__(self):
        self.close()

    # --- stepping -------------------------------------------------------------------
    def _run(self, nsteps: int) -> None:
        if nsteps <= 0:
            return
        pre = "yes" if self._setup_needed else "no"
        try:
            self.lmp.command(f"run {int(nsteps)} pre {pre} post no")
        except Exception as exc:  # LAMMPS raises plain Exception
            raise DEMError(f"LAMMPS at t = {self.time:.2f}: {exc}") from exc
        self._setup_needed = False
        # the grains' angles, which LAMMPS does not keep: trapezoid rule over the run
        # (exact for a constant spin; only checkpoints and snapshots use angles)
        w = self._grain_array("omega")[:, 2].copy()
        self._angle += 0.5 * (self._omega_prev + w) * nsteps * self.numerics.dt
        self._omega_prev = w
        self.time += nsteps * self.numerics.dt

    def step(self, nsteps: int) -> None:
        self._run(nsteps)

    def step_keep_last(self, nsteps: int) -> np.ndarray:
        """step(nsteps), returning the grains' x velocities before the last step."""
        self._run(nsteps - 1)
        vx_before = self._grain_array("v")[:, 0].copy()
        self._run(1)
        return vx_before

    # --- extraction -------------------------------------------------------------------
    def state(self) -> dict:
        """Positions, angles, velocities and spins of all grains, in grain order."""
        xg, vg = self._grain_array("x"), self._grain_array("v")
        return {"x": xg[:, 0].copy(), "y": xg[:, 1].copy(), "angle": self._angle.copy(),
                "vx": vg[:, 0].copy(), "vy": vg[:, 1].copy(),
                "omega": self._grain_array("omega")[:, 2].copy()}

    def contacts(self) -> dict:
        """Every touching pair: grain a, partner (grain index or WALL/PLATE/LID), the force
        on a from the partner, contact point and overlap (export.contacts)."""
        L = self._lammps
        after_setup = self._setup_needed
        if after_setup:   # before the first run the neighbour lists do not exist
            self._commands(["run 0 post no"])
            self._setup_needed = False
        # The first extract of a timestep runs compute_local() (LAMMPS caches it for the
        # step), so every extract, the row count included, happens at the velocities of the
        # last force evaluation; after a `run 0` those are the full-step ones it used.
        ctx = contextlib.nullcontext() if after_setup else self._half_step_velocities()
        if self._comm is not None:
            with ctx:
                vals, ids = self._local_contact_rows()
            vals, ids = parallel.rows(self._comm, vals), parallel.rows(self._comm, ids)
            return export.contacts(vals, ids, self._by_id("x")[:, :2], self.radius_by_id,
                                   self.codes)
        with ctx:
            # an empty local compute has no array: extracting it would dereference NULL
            if not self.lmp.extract_compute("pairs", L.LMP_STYLE_LOCAL, L.LMP_SIZE_ROWS):
                return export.contacts(None, None, None, None, self.codes)
            vals = np.array(self.lmp.numpy.extract_compute("pairs", L.LMP_STYLE_LOCAL,
                                                           L.LMP_TYPE_ARRAY))
            ids = np.array(self.lmp.numpy.extract_compute("pair_ids", L.LMP_STYLE_LOCAL,
                                                          L.LMP_TYPE_ARRAY))
        pos = self._by_id("x")[:, :2]
        return export.contacts(vals, ids, pos, self.radius_by_id, self.codes)

    def _local_contact_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """This rank's rows of pair/local and property/local (each touching pair is listed
        on exactly one rank, the one that holds it in its neighbour list, its ghost partner
        included; the velocities of ghost atoms are those LAMMPS sent at the last step,
        already the half-step ones of its force evaluation)."""
        L = self._lammps
        if not self.lmp.extract_compute("pairs", L.LMP_STYLE_LOCAL, L.LMP_SIZE_ROWS):
            return np.zeros((0, 5)), np.zeros((0, 2))
        vals = np.array(self.lmp.numpy.extract_compute("pairs", L.LMP_STYLE_LOCAL,
                                                       L.LMP_TYPE_ARRAY)).reshape(-1, 5)
        ids = np.array(self.lmp.numpy.extract_compute("pair_ids", L.LMP_STYLE_LOCAL,
                                                      L.LMP_TYPE_ARRAY)).reshape(-1, 2)
        if len(vals) != len(ids):   # rank by rank, before the rows are joined
            raise RuntimeError(f"LAMMPS pair/local ({len(vals)}) and property/local "
                               f"({len(ids)}) list different pairs on one rank")
        return vals, ids

    @contextlib.contextmanager
    def _half_step_velocities(self):
        """Velocities and spins of the last force evaluation while pair/local reads the
        contacts.  Velocity Verlet evaluates the forces at x(t+dt) with v(t+dt/2); pair/local
        (the pair style's single()) uses the current v(t+dt), which with gamma_n ~ 200
        misstates the damping part of a contact force by ~10% (measured on a grain sliding
        on the plate).  Going back half a kick, v - dt f / 2m (and spin, torque / I),
        reproduces the applied forces; the velocities are restored afterwards."""
        v, f, m = self._atom("v"), self._atom("f"), self._atom("rmass")
        w, tq, rad = self._atom("omega"), self._atom("torque"), self._atom("radius")
        types = self._types_local()
        moving = (types == script.GRAIN) | (types == script.LID_T)
        v0, w0 = v[moving].copy(), w.copy()
        half = 0.5 * self.numerics.dt
        v[moving] -= half * f[moving] / m[moving, None]
        if not self._build["rotation_blocked"]:
            grain = types == script.GRAIN
            w[grain, 2] -= half * tq[grain, 2] / (0.5 * m[grain] * rad[grain] ** 2)
        try:
            yield
        finally:
            v[moving] = v0
            w[:] = w0

    def set_lid_force(self, force: float) -> None:
        """Change the constant force pressing the lid down the channel (lid servo)."""
        self._lid_force = float(force)
        self._commands([script.lid_force_command(force, self.n_lid)])

    def set_plate_velocity(self, v: float) -> None:
        self._plate_v = float(v)
        self._commands(["unfix plate_move", script.plate_move_command(v)])
        self._setup_needed = True

    def _mean_x(self, atom_type: int) -> float:
        if self._comm is not None:
            return float(self._by_id("x")[self._types_by_id == atom_type, 0].mean())
        x = np.asarray(self._atom("x"))
        return float(x[self._types_local() == atom_type, 0].mean())

    @property
    def plate_x(self) -> float:
        return self._mean_x(script.PLATE_T) - 0.5 * script.FLAT_D

    @property
    def lid_x(self) -> float | None:
        return None if self.lid is None else self._mean_x(script.LID_T) + 0.5 * script.FLAT_D
