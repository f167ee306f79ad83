"""The driver: one scene's run as an object with the shape of MDAnalysis' `AnalysisBase`:
`prepare` (the chute from its packing, or the state a checkpoint saved), `sample` (step to the
next sample: guards, band statistics, records), `end_window` (steady-state verdict, lid servo,
no-flow guard), `conclude` (the run file); `run()` drives them.  The stage's I/O edge is
`run` at the bottom of this module."""
from __future__ import annotations

import dataclasses
import math
import sys
import time

import numpy as np
import xarray as xr

from .. import engines
from ..core.io import open_dataset, provenance, write_dataset
from ..core.scene import Scene
from ..engines import contract, guards
from . import column
from .checkpoint import Checkpoint, RunState, checkpoint_for
from .lid import LidServo, lid_force
from .runfile import DIAG_KEYS, WINDOW_KEYS, _run_attrs, add_column_variables, build_dataset
from .sampling import Recorder, Schedule, WindowAccumulator, contact_geometry
from .steady import PrecisionTarget, SteadyMonitor, Verdict, WindowStats


@dataclasses.dataclass(frozen=True)
class Setup:
    """What a scene's run is set up with and never changes (the chute itself and the servo
    are state: RunState)."""
    half_width: float
    tilt_deg: float
    h_lo: float             # the measured band, distance from the plate (d)
    h_hi: float
    V: float                # plate speed
    f_lid: float            # the lid's first load (0: free surface)
    g_scale: float
    column_h: float         # packed column height
    area_fraction: float
    gx: float               # gravity along the flow
    radius: np.ndarray
    grid: dict              # the column fields' cells (chuteflow.simulate.column)
    schedule: Schedule


def make_chute(scene: Scene, packing: xr.Dataset, physics_p: dict,
               p: dict) -> tuple[Setup, contract.Chute, LidServo | None]:
    """The chute of a scene from its packing: band position, lid (and servo), schedule;
    the chute of the engine `simulate.engine` names (chuteflow.engines)."""
    physics = contract.Physics.from_params(physics_p)
    engine = engines.get(p.get("engine", "pymunk"))
    b = scene.half_width
    radius = packing["radius"].values
    x0, y0 = packing["x"].values, packing["y"].values
    V = float(p["plate_speed"])
    column_h = float(packing.attrs["column_height"])
    margin = float(packing.attrs["measure_margin"])
    if scene.column == "lid":
        h_lo, h_hi = margin, column_h - margin
    else:  # free surface: the band at the lid scene's distance from the plate
        h_lo, h_hi = margin, margin + float(packing.attrs["measure_height"])
    top = float(np.min(x0 - radius))
    # gravity_scale g: every stress scales with g; for rigid grains at the same inertial
    # number (V ~ sqrt(g)) u(y) must not change, so a shift is numerical
    g_scale = float(p.get("gravity_scale", 1.0))
    gravity = (g_scale * scene.gravity[0], g_scale * scene.gravity[1])
    area_fraction = float(packing.attrs["area_fraction"])
    f_lid = (g_scale * lid_force(b, area_fraction, p["janssen_k_mu"], scene.tilt_deg)
             if scene.column == "lid" else 0.0)
    servo = LidServo.from_params(p.get("lid_servo"), f_lid) if scene.column == "lid" else None
    chute = engine.Chute(
        b, radius, x0, y0, gravity, physics, engine.numerics(p),
        wall_x_range=(top - 5.0, float(p["max_travel"]) + 5.0), plate_x=0.0,
        rotation_blocked=(scene.variant == "blocked"),
        lid_x=(top if scene.column == "lid" else None), lid_force=f_lid)
    numerics = chute.numerics
    chute.set_plate_velocity(V)
    # the column fields reach a little above the packed height (the column dilates)
    setup = Setup(half_width=b, tilt_deg=scene.tilt_deg, h_lo=h_lo, h_hi=h_hi, V=V,
                  f_lid=f_lid, g_scale=g_scale, column_h=column_h,
                  area_fraction=area_fraction, gx=gravity[0], radius=radius,
                  grid=column.grid(b, column_h + 4.0),
                  schedule=Schedule.from_params(p, V, numerics.dt))
    return setup, chute, servo


def new_state(setup: Setup, chute: contract.Chute, servo: LidServo | None, p: dict) -> RunState:
    """A run's state before its first sample."""
    b = setup.half_width
    monitor = SteadyMonitor(p, closed=chute.lid is not None)
    win = {k: [] for k in WINDOW_KEYS}
    win["steady"] = monitor.flags
    st = chute.state()
    top = chute.lid_x if chute.lid is not None else float(np.min(st["x"] - setup.radius))
    bins = np.arange(-b, b + 1e-9, p["steady_bin_width"])
    precision = PrecisionTarget(p.get("precision"), b, setup.tilt_deg == 0,
                                0.5 * (bins[1:] + bins[:-1]))
    return RunState(chute, servo, monitor, Recorder(),
                    WindowAccumulator(b, setup.schedule, p["steady_bin_width"]), precision,
                    column.ColumnAccumulator(setup.grid), {k: [] for k in DIAG_KEYS}, win, st,
                    top)


class SceneRun:
    """Drive one scene until `measure_windows` steady windows (or max_travel / a jam).
    With a `checkpoint`, the state is saved at every window end and a saved state is
    resumed from.  `SceneRun(...).run()` returns the run dataset (records, per-sample and
    per-window diagnostics, attributes: chuteflow.simulate.runfile)."""

    def __init__(self, scene: Scene, packing: xr.Dataset, physics_p: dict, p: dict,
                 log=sys.stderr, checkpoint: Checkpoint | None = None):
        if abs(float(packing.attrs["width"]) - scene.width) > 1e-9:
            raise ValueError(f"packing width {packing.attrs['width']} does not match scene "
                             f"{scene.id}")
        self.scene, self.packing, self.physics_p, self.p = scene, packing, physics_p, p
        self.log, self.checkpoint = log, checkpoint
        self.where = scene.id

    # -- the four steps ------------------------------------------------------------------
    def prepare(self) -> None:
        self.t_wall0 = time.perf_counter()
        self.setup, chute, servo = make_chute(self.scene, self.packing, self.physics_p, self.p)
        rs = self.checkpoint.load(self.log) if self.checkpoint is not None else None
        if rs is not None:
            print(f"[simulate {self.where}] resuming from its checkpoint at plate travel "
                  f"{rs.k * self.setup.schedule.sample_travel:.2f} d "
                  f"({len(rs.win['start'])} windows done)", file=self.log, flush=True)
        else:
            rs = new_state(self.setup, chute, servo, self.p)
        self.rs = rs

    def sample(self):
        """Step to the next sample; guards, per-sample diagnostics, band statistics, records."""
        rs, setup, p = self.rs, self.setup, self.p
        chute, sched, mass = rs.chute, setup.schedule, rs.chute.mass
        h_lo, h_hi = setup.h_lo, setup.h_hi
        t0 = time.perf_counter()
        vx_before = chute.step_keep_last(sched.steps_per_sample)
        rs.t_step += time.perf_counter() - t0
        travel = rs.k * sched.sample_travel
        st, ct = chute.state(), chute.contacts()
        tag = f"simulate {self.where} (t={chute.time:.1f}, plate travel {travel:.2f} d)"
        d = guards.check_state(st, ct, chute, tag,
                            overlap_max=p["overlap_spike_factor"] * p["overlap_max"],
                            ke_max=p["ke_max"], x_top=chute.lid_x,
                            overlap_name="overlap_spike_factor x overlap_max")
        guards.check_sustained_overlap(rs.diag["overlap_max"], d["overlap_max"], p["overlap_max"], tag)
        if d["overlap_max"] > p["overlap_max"]:
            print(f"[{tag}] one sample's largest overlap {d['overlap_max']:.3g} > overlap_max "
                  f"{p['overlap_max']:g} (the guard stops at two in a row or more than 1% of "
                  "samples)", file=self.log, flush=True)
        dxs = st["x"] - rs.st_prev["x"]
        flux_inst = float(np.sum(mass * dxs) / (np.sum(mass) * sched.sample_travel))
        band = (chute.plate_x - st["x"] >= h_lo) & (chute.plate_x - st["x"] <= h_hi)
        for key, val in zip(DIAG_KEYS, (
                travel, chute.time, chute.plate_x,
                chute.lid_x if chute.lid is not None else math.nan, d["ke_mean"],
                d["overlap_max"], d["overlap_mean"], d["n_contacts"], flux_inst)):
            rs.diag[key].append(val)
        # Band statistics for the steady-state test (mass-weighted flux, eq. 1).
        idx = np.nonzero(band)[0]
        y_mid = st["y"][idx] - 0.5 * (st["y"][idx] - rs.st_prev["y"][idx])
        geo = contact_geometry(st, ct, band)
        # Virial pressure (trace/2 of the contact stress) over contacts within the band;
        # the plate's push on the column (the lid servo's measure).
        band_area = 2 * setup.half_width * (h_hi - h_lo)
        rs.acc.add(y_mid, dxs[idx], mass[idx],
                   float(np.sum((ct["fx"] * geo["lx"] + ct["fy"] * geo["ly"])
                                [geo["both_in_band"]]) / (2 * band_area)),
                   -float(np.sum(ct["fx"][ct["partner"] == contract.PLATE])))
        # the column along x and the band's force budget (chuteflow.simulate.column)
        rs.column.add(column.sample_fields(st, dxs, ct, geo, chute.plate_x, mass, setup.radius,
                                           setup.grid),
                      column.band_budget(st, vx_before, ct, band, chute.plate_x, h_hi, mass,
                                         setup.gx, chute.numerics.dt, setup.grid["y_edges"]))
        if travel >= sched.record_from - 1e-9:
            rs.recorder.add(len(rs.diag["travel"]) - 1, idx, st, rs.st_prev, dxs, ct, geo)
        rs.st_prev = st
        return travel, st, flux_inst, tag

    def end_window(self, travel: float, st: dict, tag: str) -> Verdict:
        """Close a window: steady-state verdict, window records, lid servo, no-flow guard."""
        rs, setup, p, log, where = self.rs, self.setup, self.p, self.log, self.where
        chute, servo, sched = rs.chute, rs.servo, setup.schedule
        w = rs.acc.close()
        rs.column.close()
        flux = w["flux"]
        # An arched (jammed) column stands still while the plate recedes, and grains
        # resting on the plate then look like a steady plug: watch the column top (lid
        # or free surface).  Under a lid, steady state also needs the whole column to
        # follow the plate (incompressible); a free-surface column may still be dilating.
        flux_all = float(np.mean(rs.diag["flux"][-sched.samples_per_window:]))
        top_now = (chute.lid_x if chute.lid is not None
                   else float(np.min(st["x"] - setup.radius)))
        top_speed = (top_now - rs.top_prev) / sched.window_travel
        rs.top_prev = top_now
        f_lid = servo.force if servo is not None else setup.f_lid
        verdict = rs.monitor.window(WindowStats(
            travel - sched.window_travel, travel, flux, w["change"], flux_all, top_speed,
            servo is None or servo.balanced(w["plate_load"])))
        if verdict.lost:
            print(f"[simulate {where}] steady state lost at travel {travel:.1f} d "
                  f"(window flux {flux:.3f}); measuring again", file=log, flush=True)
            rs.precision.reset()
        verdict = self._precision(verdict)
        for key, val in (("start", travel - sched.window_travel), ("end", travel),
                         ("flux", flux), ("change", w["change"]),
                         ("pressure", w["pressure"]), ("flux_all", flux_all),
                         ("plate_load", w["plate_load"]), ("lid_force", f_lid)):
            rs.win[key].append(val)
        if servo is not None and not verdict.measuring and servo.active:
            # Saturated Janssen column: the walls carry all the weight, so the plate
            # pushes back exactly the lid's load; move the lid toward that fixed point
            # only while not measuring (measured windows see a constant load).
            chute.set_lid_force(servo.update(w["plate_load"]))
        _no_flow_guard(travel, flux, p, self.scene, tag)
        if verdict.jammed:
            print(f"[simulate {where}] JAMMED: for {rs.monitor.jam_windows} windows the "
                  f"column top has stood still while the plate receded (top speed "
                  f"{top_speed:.3f}, whole-column flux {flux_all:.3f}: arching between the "
                  "walls); stopping, the run is flagged unsteady", file=log, flush=True)
        return verdict

    def _precision(self, verdict: Verdict) -> Verdict:
        """With a precision target, a run keeps measuring until the target is met."""
        rs = self.rs
        if not rs.precision.active:
            return verdict
        if verdict.measuring:
            rs.precision.add(rs.acc.profiles[-1])
        reached = rs.precision.reached()
        if verdict.done and not reached["met"]:
            verdict = dataclasses.replace(verdict, done=False)  # keep measuring
        if verdict.measuring:
            print(f"[simulate {self.where}] precision after {reached['windows']} windows: "
                  f"beta se {reached['beta_se']:.3f} d (target {rs.precision.beta_target:g}), "
                  f"u se {reached['u_se']:.4f} (target {rs.precision.u_target:g})",
                  file=self.log, flush=True)
        return verdict

    def conclude(self, travel: float) -> xr.Dataset:
        """The run file of the finished run."""
        rs, setup, p, where = self.rs, self.setup, self.p, self.where
        sched = setup.schedule
        wall = rs.wall + time.perf_counter() - self.t_wall0
        monitor, t_step = rs.monitor, rs.t_step
        steady = monitor.steady and not monitor.jammed
        steps = rs.k * sched.steps_per_sample
        print(f"[simulate {where}] done: travel {travel:.2f} d, steady "
              f"{'from %.1f d' % monitor.onset if steady else 'NOT reached'}, {steps} steps in "
              f"{wall:.1f} s ({steps / t_step:,.0f} steps/s stepping)", file=self.log,
              flush=True)
        cat, ccat = rs.recorder.arrays()
        attrs = _run_attrs(self.scene, setup, rs.servo, sched, monitor, rs.win,
                           rs.acc.profiles, p, rs.chute,
                           dict(travel=travel, steps=steps, t_step=t_step, wall=wall))
        if rs.precision.active:
            attrs.update(self._precision_attrs(steady))
        ds = build_dataset(setup.radius, rs.chute.mass, rs.diag, cat, ccat, rs.win, attrs)
        return add_column_variables(ds, rs.column, setup.grid)

    def _precision_attrs(self, steady: bool) -> dict:
        rs, p = self.rs, self.p
        reached = rs.precision.reached()
        if not reached["met"]:
            print(f"[simulate {self.where}] PRECISION NOT REACHED within max_travel "
                  f"{p['max_travel']:g} d: beta se {reached['beta_se']:.3f} d (target "
                  f"{rs.precision.beta_target:g}), u se {reached['u_se']:.4f} (target "
                  f"{rs.precision.u_target:g})", file=self.log, flush=True)
        return dict(precision_target_beta_se=rs.precision.beta_target,
                    precision_target_u_se=rs.precision.u_target,
                    precision_beta_se=reached["beta_se"], precision_u_se=reached["u_se"],
                    precision_met=int(reached["met"]),
                    precision_capped=int(not reached["met"] and steady))

    # -- the loop ------------------------------------------------------------------------
    def run(self) -> xr.Dataset:
        self.prepare()
        rs, sched, p = self.rs, self.setup.schedule, self.p
        k0, last_log = rs.k, time.perf_counter()
        for k in range(k0 + 1, sched.total_samples + 1):
            rs.k = k
            travel, st, flux_inst, tag = self.sample()
            if k % sched.samples_per_window == 0:
                verdict = self.end_window(travel, st, tag)
                if verdict.done or verdict.jammed:
                    break
                if self.checkpoint is not None:
                    # the saved state carries the wall time spent so far, this attempt included
                    self.checkpoint.save(dataclasses.replace(
                        rs, wall=rs.wall + time.perf_counter() - self.t_wall0))
            now = time.perf_counter()
            if now - last_log >= p["progress_seconds"] or k == k0 + 1:
                self.progress(travel, flux_inst)
                last_log = now
        return self.conclude(travel)

    def progress(self, travel: float, flux_inst: float) -> None:
        """One progress line: travel against the goal, flux, steady state, rate, time left.
        With a precision target the goal counts the windows the target still needs."""
        rs, sched, p = self.rs, self.setup.schedule, self.p
        monitor, precision, chute = rs.monitor, rs.precision, rs.chute
        rate = rs.k * sched.steps_per_sample / max(rs.t_step, 1e-9)
        windows = p["measure_windows"]
        if precision is not None and precision.active and precision.profiles:
            windows = max(windows, precision.windows_needed())
        goal = sched.expected_travel if not monitor.steady else (
            monitor.onset + windows * sched.window_travel)
        goal = min(goal, float(p["max_travel"]))
        left_steps = max(0.0, goal - travel) / (self.setup.V * chute.numerics.dt)
        print(f"[simulate {self.where}] travel {travel:6.2f}/{goal:.1f} d "
              f"({100 * travel / goal:5.1f}%), flux {flux_inst:5.3f}, "
              f"steady {'yes @%.1f d' % monitor.onset if monitor.steady else 'no'}, "
              f"{rate:,.0f} steps/s ({rate * chute.n:,.0f} grain-steps/s), "
              f"~{left_steps / rate:,.0f} s left", file=self.log, flush=True)


def run_scene(scene: Scene, packing: xr.Dataset, physics_p: dict, p: dict,
              log=sys.stderr, checkpoint: Checkpoint | None = None) -> xr.Dataset:
    """One scene's run dataset (SceneRun)."""
    return SceneRun(scene, packing, physics_p, p, log, checkpoint).run()


def _no_flow_guard(travel: float, flux: float, p: dict, scene: Scene, tag: str) -> None:
    if travel >= p["min_travel"] and flux < p["no_flow_flux"]:
        raise contract.DEMError(
            f"{tag}: no flow — the measured section moves at {flux:.2f} of the plate "
            f"speed (guard no_flow_flux = {p['no_flow_flux']}); the tilt "
            f"{scene.tilt_deg:g} deg may be beyond the flow limit 90 deg - wall "
            "friction angle, or the material has arched")


def run(scene_id: str, packing_path: str, cfg: dict, out_path: str, log=sys.stderr) -> None:
    """I/O edge of the simulate stage."""
    t0 = time.perf_counter()
    scene = Scene.parse(scene_id)
    packing = open_dataset(packing_path, stage="pack", require=("radius", "x", "y"))
    ckpt = checkpoint_for(out_path, scene, cfg, packing)
    ds = run_scene(scene, packing, cfg["physics"], cfg["simulate"], log, checkpoint=ckpt)
    ds.attrs.update(provenance("simulate", cfg, time.perf_counter() - t0,
                               scene=scene.as_dict(), packing=str(packing_path)))
    write_dataset(ds, out_path)
    ckpt.remove()  # the run is complete: its checkpoint must not outlive it
