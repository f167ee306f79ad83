"""The fully developed column: a vertical channel periodic along the flow (LAMMPS).

No plate, no lid, no ends: a length L of the saturated column between the chute's two rows
of touching rods, gravity along x.  The plate's and the walls' jobs are done by two
controls:

- the flux (eq. 1) is a constraint, not a feedback: the grains' centre-of-mass velocity
  along x is held at zero every step (`fix momentum`), and the rods slide upward at the
  plate speed V, so the grains move down at mean V relative to the walls whatever the
  forces do (the uniform force this takes is the constraint's reaction: the plate's job
  spread over the column);
- the walls carry the weight: each rod row is a rigid body free in y, pushed inward with a
  normal stress sigma_w, which a slow servo moves (only while not measuring, as the lid
  scene's lid servo) until the rods' drag along x equals the column's weight, so that the
  constraint's mean force is zero: the saturated Janssen state.

This is a kinematic design: the flux cannot jam or run away, unlike a gravity-driven
periodic channel at fixed solid fraction (whose flux is the material's answer, fast, not
quasi-static) or a force controller on the flux (hypersensitive to the wall load in the
quasi-static limit).  The run reports the servo's history so a reader can check the state.
"""
from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass

import numpy as np

from ..contract import WALL
from . import export
from .library import commands, instance, load
from .params import LammpsNumerics

GRAIN, ROD_LO, ROD_HI = 1, 2, 3


@dataclass(frozen=True)
class PeriodicColumn:
    """One periodic column: bin 2b = width, period `length` (d), plate speed V."""
    width: float
    length: float
    plate_speed: float = 0.05
    settle_travel: float = 20.0      # travel (d) with the servo on before measuring
    window_travel: float = 10.0
    windows: int = 4
    sample_travel: float = 0.25
    servo_travel: float = 5.0        # travel between servo updates
    servo_gain: float = 0.5
    servo_max_change: float = 0.3
    k_mu_start: float = 0.3          # first wall stress: the column's weight / (2 L K mu)
    seed: int = 1
    diameters: tuple = (0.8, 1.2)
    fraction_small: float = 0.5
    friction: float = math.tan(math.radians(19.5))
    wall_friction: float = math.tan(math.radians(19.5))
    fill_fraction: float = 0.815     # solid fraction the grain count is sized for
    rod_density: float = 5.0         # rods' mass per area (a row weighs ~4 grain layers)
    rod_diameter: float = 1.0        # the walls: rows of rods this wide, this far apart
    rod_spacing: float = 1.0

    def __post_init__(self):
        if self.width < 3 * max(self.diameters):
            raise ValueError(f"periodic column: width 2b = {self.width:g} is below 3 large "
                             "grains")
        rods = self.length / self.rod_spacing
        if self.length < max(self.width, 10.0) or abs(rods - round(rods)) > 1e-9:
            raise ValueError(f"periodic column: length = {self.length:g} must be a whole "
                             f"number of rods ({self.rod_spacing:g} d apart) and at least "
                             f"max(2b, 10) = {max(self.width, 10.0):g}, so the period does not "
                             "cut the arches")

    @property
    def n_rods(self) -> int:
        return int(round(self.length / self.rod_spacing))

    @property
    def half_width(self) -> float:
        return 0.5 * self.width


def start_grains(c: PeriodicColumn):
    """Radii and positions of a loose start filling the channel widened so that, at
    `fill_fraction`, the grains fill exactly 2b x L: the walls' push compresses it."""
    rng = np.random.default_rng(c.seed)
    mean_area = math.pi / 4 * (c.fraction_small * c.diameters[0] ** 2
                               + (1 - c.fraction_small) * c.diameters[1] ** 2)
    n = int(round(c.fill_fraction * c.width * c.length / mean_area))
    n_small = int(round(c.fraction_small * n))
    d = np.array([c.diameters[0]] * n_small + [c.diameters[1]] * (n - n_small))
    rng.shuffle(d)
    pitch = max(c.diameters) * 1.02
    nx = int(c.length // pitch)
    ny = math.ceil(n / nx)
    x = (np.arange(n) % nx + 0.5) * (c.length / nx) + rng.uniform(-0.05, 0.05, n)
    y = (np.arange(n) // nx - 0.5 * (ny - 1)) * pitch
    return 0.5 * d, x % c.length, y, 0.5 * ny * pitch + 0.5


class PeriodicColumnRun:
    """The LAMMPS instance of one periodic column; `run()` returns its window profiles
    and the controls' history."""

    def __init__(self, c: PeriodicColumn, numerics: LammpsNumerics, progress=None):
        self.c, self.num = c, numerics
        numerics.check(0.5 * min(c.diameters))
        self.progress = progress or (lambda m: None)
        self.lmp = instance(load())
        self.radius, x, y, y_wall0 = start_grains(c)
        self.n = len(self.radius)
        self.m = math.pi * self.radius ** 2
        self.weight = float(self.m.sum())            # g = 1
        r_rod = 0.5 * c.rod_diameter
        xs = (np.arange(c.n_rods) + 0.5) * c.rod_spacing
        span = y_wall0 + r_rod + 2.0
        self._cmds(["units lj", "dimension 2", "atom_style sphere",
                    "atom_modify map array sort 0 0.0", "boundary p f p",
                    "comm_modify vel yes",
                    f"region box block 0 {c.length:.10g} {-span:.10g} {span:.10g} -0.5 0.5",
                    "create_box 3 box"])
        ax = np.concatenate([x, xs, xs])
        ay = np.concatenate([y, np.full(len(xs), -y_wall0 - r_rod),
                             np.full(len(xs), y_wall0 + r_rod)])
        types = [GRAIN] * self.n + [ROD_LO] * len(xs) + [ROD_HI] * len(xs)
        pos = np.column_stack([ax, ay, np.zeros(len(ax))]).ravel()
        self.lmp.create_atoms(len(ax), list(range(1, len(ax) + 1)), types, pos.tolist())
        for i, r in enumerate(self.radius):
            self.lmp.command(f"set atom {i + 1} diameter {2 * r:.10g}")
        kn, gn = numerics.kn, numerics.gamma_n
        kt = numerics.kt_ratio * kn
        law = f"gran/hooke/history {kn:.10g} {kt:.10g} {gn:.10g} {0.5 * gn:.10g}"
        mus = sorted({c.friction, c.wall_friction})
        pair = ([f"pair_style {law} {mus[0]:.10g} 1", "pair_coeff * *"] if len(mus) == 1 else
                ["pair_style hybrid " + " ".join(f"{law} {m:.10g} 1" for m in mus),
                 f"pair_coeff {GRAIN} {GRAIN} gran/hooke/history {mus.index(c.friction) + 1}",
                 (f"pair_coeff {GRAIN} {ROD_LO}*{ROD_HI} gran/hooke/history "
                 f"{mus.index(c.wall_friction) + 1}"),
                 f"pair_coeff {ROD_LO}*{ROD_HI} {ROD_LO}*{ROD_HI} none"])
        self._cmds([f"set type {ROD_LO}*{ROD_HI} diameter {c.rod_diameter:.10g}",
                    "group grains type 1", f"group lo type {ROD_LO}", f"group hi type {ROD_HI}",
                    "group walls union lo hi",
                    "set group grains density/disc 1.0",
                    f"set group walls density/disc {c.rod_density:g}",
                    *pair,
                    f"neighbor {numerics.skin:g} bin", "neigh_modify delay 0 every 1 check yes",
                    "neigh_modify exclude type 2 2", "neigh_modify exclude type 3 3",
                    "neigh_modify exclude type 2 3",
                    "fix integrate grains nve/sphere disc", "fix walls_integrate walls nve",
                    "variable push_lo equal 0.0", "variable push_hi equal 0.0",
                    "fix push_lo lo aveforce NULL v_push_lo NULL",
                    "fix push_hi hi aveforce NULL v_push_hi NULL",
                    "fix hold_lo lo setforce 0.0 NULL 0.0", "fix hold_hi hi setforce 0.0 NULL 0.0",
                    "fix enforce2d all enforce2d", f"timestep {numerics.dt:.10g}", "thermo 0",
                    "compute sa grains stress/atom NULL pair",
                    "compute pairs all pair/local dist fx fy p1 p2 cutoff radius",
                    "compute pair_ids all property/local patom1 patom2 cutoff radius"])
        self.n_rods = len(xs)
        self.radius_by_id = np.concatenate([[0.0], self.radius, np.full(2 * len(xs), r_rod)])
        self.sigma_w = self.weight / (2 * c.length * c.k_mu_start)

    def _cmds(self, cmds):
        commands(self.lmp, cmds)

    def _set_push(self, sigma_w: float) -> None:
        f = sigma_w * self.c.length / self.n_rods     # per rod, inward
        self._cmds([f"variable push_lo equal {f:.12g}", f"variable push_hi equal {-f:.12g}"])

    def _wall_drag(self) -> float:
        """The grains' force on both rod rows along x (the fixes' sums before zeroing)."""
        lo = self.lmp.extract_fix("hold_lo", 0, 1, 0)
        hi = self.lmp.extract_fix("hold_hi", 0, 1, 0)
        return float(lo + hi)

    def _state(self):
        n = self.n
        x = np.array(self.lmp.numpy.extract_atom("x")[: n + 2 * self.n_rods, :2])
        v = np.array(self.lmp.numpy.extract_atom("v")[:n, :2])
        return x, v

    def compress(self, max_time: float = 400.0) -> float:
        """The walls' push at rest (no gravity, damped) until the rods stop moving."""
        self._set_push(self.sigma_w)
        self._cmds(["fix damp grains viscous 1.0", "run 0"])
        t, chunk = 0.0, 2000
        last = None
        while t < max_time:
            self._cmds([f"run {chunk} pre no post no"])
            t += chunk * self.num.dt
            x, v = self._state()
            w = float(x[self.n + self.n_rods, 1] - x[self.n, 1])
            if last is not None and abs(w - last) < 1e-3 and float(np.abs(v).max()) < 1e-2:
                break
            last = w
        self._cmds(["unfix damp"])
        return t

    def run(self, on_sample=None, on_start=None) -> dict:
        """Settle with the servo on, then measure `windows` windows with it fixed; the hooks
        `on_start()` (the flow set up) and `on_sample(i, window)` (window None while settling,
        before the servo moves) may read the state: `grains`, `contacts`."""
        c = self.c
        t_compress = self.compress()
        V = c.plate_speed
        self._cmds(["velocity walls set -%.12g NULL NULL" % V,
                    "fix flux grains momentum 1 linear 1 0 0",
                    "fix gravity grains gravity 1.0 vector 1 0 0", "run 0"])
        if on_start is not None:
            on_start()
        steps = max(1, int(round(c.sample_travel / (V * self.num.dt))))
        per_window = int(round(c.window_travel / c.sample_travel))
        n_settle = int(round(c.settle_travel / c.sample_travel))
        per_servo = int(round(c.servo_travel / c.sample_travel))
        n_samples = n_settle + c.windows * per_window
        b = c.half_width
        n_bins = int(round(c.width))
        acc = {k: np.zeros((c.windows, n_bins)) for k in
               ("mass", "momentum", "sxx", "syy", "sxy", "area")}
        hist = {k: [] for k in ("travel", "sigma_w", "drag_over_weight", "gap")}
        drag = []
        t0, last = time.perf_counter(), 0.0
        for i in range(n_samples):
            self._cmds([f"run {steps} pre no post no"])
            x, v = self._state()
            drag.append(self._wall_drag() / self.weight)
            gap = float(x[self.n + self.n_rods:, 1].mean()
                        - x[self.n:self.n + self.n_rods, 1].mean()) - c.rod_diameter
            hist["travel"].append((i + 1) * c.sample_travel)
            hist["sigma_w"].append(self.sigma_w)
            hist["drag_over_weight"].append(drag[-1])
            hist["gap"].append(gap)
            if on_sample is not None:
                on_sample(i, (i - n_settle) // per_window if i >= n_settle else None)
            if i < n_settle and (i + 1) % per_servo == 0:
                ratio = float(np.mean(drag[-per_servo:]))
                change = float(np.clip(c.servo_gain * (1 - ratio), -c.servo_max_change,
                                       c.servo_max_change))
                self.sigma_w *= 1 + change
                self._set_push(self.sigma_w)
            if i >= n_settle:
                self._accumulate(acc, (i - n_settle) // per_window, x, v, n_bins)
            now = time.perf_counter()
            if now - last > 15 or i == n_samples - 1:
                done = (i + 1) / n_samples
                self.progress(f"periodic 2b = {c.width:g}, L = {c.length:g}: {100 * done:.0f}% "
                              f"(travel {(i + 1) * c.sample_travel:.1f} d), sigma_w "
                              f"{self.sigma_w:.2f}, drag/weight {np.mean(drag[-20:]):.3f}, "
                              f"{(now - t0) / done * (1 - done):.0f} s left")
                last = now
        cnt = per_window
        return {"u": acc["momentum"] / np.maximum(acc["mass"], 1e-12),
                "sigma_x": acc["sxx"] / cnt, "sigma_y": acc["syy"] / cnt,
                "tau": acc["sxy"] / cnt, "C": acc["area"] / cnt,
                "y": -b + (np.arange(n_bins) + 0.5) * c.width / n_bins,
                "history": {k: np.array(v) for k, v in hist.items()},
                "n_settle": n_settle, "n_grains": self.n, "weight": self.weight,
                "wall_seconds": time.perf_counter() - t0, "compress_time": t_compress}

    def _accumulate(self, acc: dict, window: int, x, v, n_bins: int) -> None:
        """Add one sample's grains to the window's bins across the channel (1 d wide,
        centred between the rod rows): mass, momentum relative to the walls (in V),
        contact stress and grain area."""
        c = self.c
        s = np.array(self.lmp.numpy.extract_compute("sa", 1, 2)[: self.n])
        rods = x[self.n:]
        centre = 0.5 * (rods[self.n_rods:, 1].mean() + rods[: self.n_rods, 1].mean())
        yy = x[: self.n, 1] - centre
        k = np.clip(((yy + c.half_width) / c.width * n_bins).astype(int), 0, n_bins - 1)
        cell = c.length * c.width / n_bins
        u = (v[:, 0] + c.plate_speed) / c.plate_speed
        for name, wgt in (("mass", self.m), ("momentum", self.m * u),
                          ("sxx", -s[:, 0] / cell), ("syy", -s[:, 1] / cell),
                          ("sxy", -s[:, 3] / cell), ("area", self.m / cell)):
            acc[name][window] += np.bincount(k, weights=wgt, minlength=n_bins)

    # --- the state in the run-file contract (chuteflow.simulate.periodic) -------------
    def _by_id(self, name: str) -> np.ndarray:
        """A per-atom array in atom-id order (row 0 unused: grains are ids 1..n)."""
        n_all = self.n + 2 * self.n_rods
        ids = np.asarray(self.lmp.numpy.extract_atom("id")[:n_all], np.int64)
        return export.by_id(ids, np.array(self.lmp.numpy.extract_atom(name)[:n_all]), n_all)

    def grains(self) -> dict:
        """Positions (x wrapped into the period), velocities and spins of the grains, in
        grain order, in the box frame (the rods slide at -V along x in it)."""
        n = self.n
        x, v = self._by_id("x")[1:n + 1], self._by_id("v")[1:n + 1]
        return {"x": x[:, 0] % self.c.length, "y": x[:, 1].copy(), "vx": v[:, 0].copy(),
                "vy": v[:, 1].copy(), "omega": self._by_id("omega")[1:n + 1, 2].copy()}

    def rod_rows_y(self) -> tuple[float, float]:
        """Mean y of the lower and upper rod rows' centres."""
        y = self._by_id("x")[self.n + 1:, 1]
        return float(y[:self.n_rods].mean()), float(y[self.n_rods:].mean())

    def contacts(self) -> dict:
        """Every touching pair as chuteflow.engines.lammps.export.contacts gives it
        (grain a, partner index or WALL for a rod, force on a, contact point, overlap),
        the partner taken at its image nearest to a (periodic along x), the forces at the
        velocities of the last force evaluation."""
        L = load()
        with self._half_step_velocities():
            if not self.lmp.extract_compute("pairs", L.LMP_STYLE_LOCAL, L.LMP_SIZE_ROWS):
                return export.contacts(None, None, None, None, self.codes)
            vals = np.array(self.lmp.numpy.extract_compute("pairs", L.LMP_STYLE_LOCAL,
                                                           L.LMP_TYPE_ARRAY))
            ids = np.array(self.lmp.numpy.extract_compute("pair_ids", L.LMP_STYLE_LOCAL,
                                                          L.LMP_TYPE_ARRAY))
        return export.contacts(vals, ids, self._by_id("x")[:, :2], self.radius_by_id,
                               self.codes, period_x=self.c.length)

    @property
    def codes(self) -> np.ndarray:
        """Partner code of every atom id (entry 0 unused): grain index, or WALL for a rod."""
        return np.concatenate([[WALL], np.arange(self.n),
                               np.full(2 * self.n_rods, WALL)]).astype(np.int32)

    @contextlib.contextmanager
    def _half_step_velocities(self):
        """The velocities (and the grains' spins) half a kick back, those of the last force
        evaluation, while pair/local reads the contacts (as the lid engine's
        LammpsChute._half_step_velocities, which says why); restored afterwards."""
        n_all = self.n + 2 * self.n_rods
        v = self.lmp.numpy.extract_atom("v")[:n_all]
        f = self.lmp.numpy.extract_atom("f")[:n_all]
        m = self.lmp.numpy.extract_atom("rmass")[:n_all]
        w = self.lmp.numpy.extract_atom("omega")[:n_all]
        tq = self.lmp.numpy.extract_atom("torque")[:n_all]
        rad = self.lmp.numpy.extract_atom("radius")[:n_all]
        grain = np.asarray(self.lmp.numpy.extract_atom("type")[:n_all]) == GRAIN
        v0, w0 = v.copy(), w.copy()
        half = 0.5 * self.num.dt
        v[:] -= half * f / m[:, None]
        w[grain, 2] -= half * tq[grain, 2] / (0.5 * m[grain] * rad[grain] ** 2)
        try:
            yield
        finally:
            v[:] = v0
            w[:] = w0

    def close(self):
        self.lmp.close()
