"""The fully developed column as a pipeline scene (`scenes.column: periodic`).

A length L of the saturated column, periodic along the flow, between the chute's two rows of
rods, with no plate, no lid and no ends (chuteflow.engines.lammps.periodic_chute: the flux
held by a constraint, the walls' normal load by a slow servo that makes them carry the
column's weight).  This module runs one such scene from the config and writes the run file
of the lid scene's contract (chuteflow.simulate.runfile), so that the profile and fit stages
run on it unchanged:

- the band is the whole cell: `band_h_lo` 0, `band_h_hi` L, `plate_x` L at every sample,
  grain x wrapped into [0, L), every contact's branch vector across the period to the
  partner's nearest image, and the attribute `periodic_length` L (the profile stage then
  counts every contact once, whole);
- velocities and displacements are relative to the walls (the rods slide at -V in the
  box), y relative to the middle between the rod rows;
- the first window is the servo's settling (never steady); the measured windows follow
  with the servo fixed.  The run is steady when the rods' drag over the column's weight,
  averaged over the measured windows, is within `simulate.periodic.drag_tolerance` of 1
  (the saturated Janssen state); how the controls settled is in the run file
  (`control_*` variables and attributes);
- the column fields along x, the lid's sigma_x and the band's end terms have no meaning
  without ends and are not written (chuteflow.profile.alongflow.has_column is false).

Only the LAMMPS engine has periodic boundaries; vertical bins with free rotation only.
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np
import xarray as xr

from ..core.geometry import periodic_length
from ..core.io import provenance, var, write_dataset
from ..core.scene import Scene
from ..engines.contract import DEMError
from .runfile import GRAIN_DENSITY_G_CM3, GRAIN_DIAMETER_MM, build_dataset
from .sampling import Recorder
from .steady import window_profile

ENGINE = "lammps"


class PeriodicSceneError(ValueError):
    """A periodic scene that cannot run as asked (engine, tilt, variant, length)."""


def check_scene(scene: Scene, sim: dict, physics_p: dict) -> None:
    """Refuse, by name, what the periodic column cannot run."""
    engine = sim.get("engine", "pymunk")
    if engine != ENGINE:
        raise PeriodicSceneError(
            f"{scene.id}: scenes.column: periodic runs on simulate.engine: lammps only "
            f"(LAMMPS' periodic boundaries; pymunk's Chipmunk has none), got {engine!r}")
    if scene.tilt_deg != 0.0:
        raise PeriodicSceneError(
            f"{scene.id}: the periodic column runs vertical bins only (tilt 0): across a "
            "tilted bin gravity loads one wall more than the other, which the walls' one "
            "load servo cannot hold; run tilted bins with scenes.column: lid")
    if scene.variant != "free":
        raise PeriodicSceneError(f"{scene.id}: the periodic column runs free rotation only "
                                 "(variant free)")
    wall = physics_p.get("wall") or {}
    if wall.get("kind", "rods") != "rods":
        raise PeriodicSceneError(f"{scene.id}: the periodic column's walls are rows of rods "
                                 "(physics.wall.kind: rods)")
    q = sim["periodic"]
    spacing = float(wall.get("rod_spacing") or wall.get("rod_diameter", 1.0))
    L = periodic_length(scene.width, q, spacing)
    if L < scene.width:
        raise PeriodicSceneError(
            f"simulate.periodic.length = {L:g} is below 2b = {scene.width:g} of {scene.id}: "
            "a period shorter than the channel cuts the arches that span it")
    if abs(L / spacing - round(L / spacing)) > 1e-9:
        raise PeriodicSceneError(
            f"simulate.periodic.length = {L:g} is not a whole number of rods "
            f"(physics.wall.rod_spacing = {spacing:g})")


def column_spec(scene: Scene, physics_p: dict, sim: dict):
    """The PeriodicColumn of a scene from the physics and simulate sections."""
    from ..engines.lammps.periodic_chute import PeriodicColumn

    q = sim["periodic"]
    wall = physics_p.get("wall") or {}
    d_rod = float(wall.get("rod_diameter", 1.0))
    spacing = float(wall.get("rod_spacing") or d_rod)
    windows = int(sim["measure_windows"])
    return PeriodicColumn(
        width=scene.width, length=periodic_length(scene.width, q, spacing),
        plate_speed=float(sim["plate_speed"]), settle_travel=float(q["settle_travel"]),
        window_travel=float(sim["window_travel"]), windows=windows,
        sample_travel=float(sim["sample_travel"]), servo_travel=float(q["servo_travel"]),
        servo_gain=float(q["servo_gain"]), servo_max_change=float(q["servo_max_change"]),
        k_mu_start=float(q["k_mu_start"]), seed=scene.seed,
        diameters=tuple(float(d) for d in physics_p["grain_diameters"]),
        fraction_small=float(physics_p["fraction_small"]),
        friction=math.tan(math.radians(physics_p["friction_angle_deg"])),
        wall_friction=math.tan(math.radians(physics_p["wall_friction_angle_deg"])),
        fill_fraction=float(q["fill_fraction"]), rod_density=float(q["rod_density"]),
        rod_diameter=d_rod, rod_spacing=spacing)


def branch_vectors(st: dict, ct: dict, period: float) -> dict:
    """contact_geometry's dict for a periodic cell: branch vectors to the partner's nearest
    image (or to the contact point, for a rod), every contact in the band. The grains `st`
    and the contact points `ct` must be in one frame (PeriodicRecorder.walls_frame)."""
    a, partner = ct["a"], ct["partner"]
    ax, ay = st["x"][a], st["y"][a]
    grain = partner >= 0
    p = np.maximum(partner, 0)
    lx = np.where(grain, ax - st["x"][p], ax - ct["cx"])
    lx = lx - period * np.round(lx / period)      # x is wrapped into the period
    ly = np.where(grain, ay - st["y"][p], ay - ct["cy"])
    every = np.ones(len(a), bool)
    return {"ax": ax, "ay": ay, "lx": lx, "ly": ly, "in_band": every, "both_in_band": every}


class PeriodicRecorder:
    """The on_sample hook of a PeriodicColumnRun: per-sample diagnostics, the measured
    samples' grain and contact records, the walls' frame (chuteflow.simulate.runfile)."""

    def __init__(self, run, sample_travel: float, dt_sample: float):
        self.run, self.c = run, run.c
        self.ds, self.dt_sample = sample_travel, dt_sample
        self.diag = {k: [] for k in ("travel", "time", "plate_x", "lid_x", "ke_mean",
                                     "overlap_max", "overlap_mean", "n_contacts", "flux")}
        self.recorder = Recorder()
        self.window_of: list[int] = []       # -1 while settling
        self.moves: list[tuple] = []         # (window, y, dx) of every sample
        self.sxx: list[float] = []           # the cell's mean contact sigma_x, per sample
        self.pressure: list[float] = []
        self.prev = None
        self.mass = run.m

    def start(self) -> None:
        """The state the first sample's displacements count from (the flow set up)."""
        self.prev = self.walls_frame(self.run.grains())

    def walls_frame(self, g: dict, ct: dict | None = None):
        """The grains (and the contacts' points, given `ct`) in the walls' frame: y from the
        midline between the rod rows, velocities relative to the rods. Grains and contact
        points must move together: a rod contact's branch vector is the grain's centre
        minus its contact point."""
        lo, hi = self.run.rod_rows_y()
        mid = 0.5 * (lo + hi)
        st = {**g, "y": g["y"] - mid, "vx": g["vx"] + self.c.plate_speed}
        if ct is None:
            return st
        return st, {**ct, "cy": ct["cy"] - mid}

    def __call__(self, i: int, window: int | None) -> None:
        c, run = self.c, self.run
        st, ct = self.walls_frame(run.grains(), run.contacts())
        dx = st["x"] - self.prev["x"]
        dx = dx - c.length * np.round(dx / c.length) + c.plate_speed * self.dt_sample
        geo = branch_vectors(st, ct, c.length)
        m = self.mass
        ke = 0.5 * m * (st["vx"] ** 2 + st["vy"] ** 2)
        dia = 2.0 * run.radius[ct["a"]]
        over = ct["overlap"] / dia if len(dia) else np.zeros(1)
        area = c.length * c.width
        for key, val in (("travel", (i + 1) * self.ds), ("time", (i + 1) * self.dt_sample),
                         ("plate_x", c.length), ("lid_x", math.nan),
                         ("ke_mean", float(ke.mean())), ("overlap_max", float(over.max())),
                         ("overlap_mean", float(over.mean())),
                         ("n_contacts", int(len(ct["a"]))),
                         ("flux", float(np.sum(m * dx) / (np.sum(m) * self.ds)))):
            self.diag[key].append(val)
        if not np.all(np.isfinite(st["x"])) or float(over.max()) > 0.5:
            raise DEMError(f"periodic column 2b = {c.width:g} at travel {(i + 1) * self.ds:.2f}"
                           f" d: overlap {float(over.max()):.3g} of a diameter or a lost grain")
        self.window_of.append(-1 if window is None else int(window))
        self.moves.append((self.window_of[-1], st["y"], dx))
        virial_xx = float(np.sum(ct["fx"] * geo["lx"]))
        virial_yy = float(np.sum(ct["fy"] * geo["ly"]))
        self.sxx.append(virial_xx / area)              # compressive-positive
        self.pressure.append(0.5 * (virial_xx + virial_yy) / area)
        if window is not None:
            self.recorder.add(i, np.arange(run.n), st, self.prev, dx, ct, geo)
        self.prev = st


def _windows(rec: PeriodicRecorder, out: dict, c, tolerance: float) -> tuple[dict, dict]:
    """The window table (window 0: the servo's settling, never steady) and the controls'
    settling summary."""
    w_of = np.array(rec.window_of)
    drag = np.asarray(out["history"]["drag_over_weight"])
    meas = w_of >= 0
    per_window = [drag[w_of == w].mean() for w in range(c.windows)]
    d_mean = float(drag[meas].mean())
    d_se = (float(np.std(per_window, ddof=1) / math.sqrt(len(per_window)))
            if len(per_window) > 1 else math.nan)
    steady = abs(d_mean - 1.0) <= tolerance
    win = {k: [] for k in ("start", "end", "flux", "change", "steady", "pressure",
                           "flux_all", "plate_load", "lid_force")}
    travel = np.asarray(rec.diag["travel"])
    prof_prev = None
    for w in range(-1, c.windows):
        sel = np.nonzero(w_of == w)[0]
        y = np.concatenate([rec.moves[k][1] for k in sel])
        dx = np.concatenate([rec.moves[k][2] for k in sel])
        prof = window_profile(y, dx, rec.ds, c.half_width, 1.0)
        flux = float(np.mean([rec.diag["flux"][k] for k in sel]))
        win["start"].append(float(travel[sel[0]] - rec.ds))
        win["end"].append(float(travel[sel[-1]]))
        win["flux"].append(flux)
        win["flux_all"].append(flux)
        win["change"].append(math.inf if prof_prev is None else
                             float(np.nanmean(np.abs(prof - prof_prev))))
        win["steady"].append(int(w >= 0 and steady))
        win["pressure"].append(float(np.mean([rec.pressure[k] for k in sel])))
        win["plate_load"].append(math.nan)
        win["lid_force"].append(0.0)
        prof_prev = prof
    sigma_w = float(out["history"]["sigma_w"][-1])
    sxx = float(np.mean(np.asarray(rec.sxx)[meas]))
    summary = {"control_drag_over_weight": d_mean, "control_drag_over_weight_se": d_se,
               "control_drag_tolerance": tolerance, "control_converged": int(steady),
               "control_sigma_w": sigma_w, "control_sigma_x": sxx,
               "control_K": sigma_w / sxx if sxx > 0 else math.nan,
               "control_gap": float(np.mean(np.asarray(out["history"]["gap"])[meas])),
               "control_servo_travel": float(c.servo_travel),
               "control_servo_gain": float(c.servo_gain)}
    return win, summary


def run_periodic(scene: Scene, physics_p: dict, sim: dict, log=sys.stderr) -> xr.Dataset:
    """One periodic scene's run dataset (the run-file contract, the module docstring)."""
    from ..engines.lammps.params import LammpsNumerics
    from ..engines.lammps.periodic_chute import PeriodicColumnRun

    check_scene(scene, sim, physics_p)
    c = column_spec(scene, physics_p, sim)
    numerics = LammpsNumerics.from_params(sim["lammps"])
    t_wall0 = time.perf_counter()
    run = PeriodicColumnRun(c, numerics, progress=lambda m: print(
        f"[simulate {scene.id}] {m}", file=log, flush=True))
    try:
        steps = max(1, int(round(c.sample_travel / (c.plate_speed * numerics.dt))))
        rec = PeriodicRecorder(run, steps * c.plate_speed * numerics.dt, steps * numerics.dt)
        out = run.run(on_sample=rec, on_start=rec.start)
    finally:
        run.close()
    wall = time.perf_counter() - t_wall0
    win, control = _windows(rec, out, c, float(sim["periodic"]["drag_tolerance"]))
    if not control["control_converged"]:
        print(f"[simulate {scene.id}] the walls' servo did NOT settle: drag/weight "
              f"{control['control_drag_over_weight']:.3f} over the measured windows, beyond "
              f"simulate.periodic.drag_tolerance {control['control_drag_tolerance']:g}; the "
              "run is flagged unsteady (lengthen simulate.periodic.settle_travel)",
              file=log, flush=True)
    cat, ccat = rec.recorder.arrays()
    total_steps = steps * len(rec.diag["travel"])
    attrs = _attrs(scene, c, numerics, steps, rec, win, out, control, total_steps, wall)
    ds = build_dataset(run.radius, run.m, rec.diag, cat, ccat, win, attrs)
    hist = out["history"]
    ds["control_sigma_w"] = var(hist["sigma_w"], ("sample",), "rho_s g d",
                                "the walls' normal stress (servo)")
    ds["control_drag_over_weight"] = var(hist["drag_over_weight"], ("sample",), "1",
                                         "the rods' drag along x over the column's weight")
    ds["control_gap"] = var(hist["gap"], ("sample",), "d",
                            "distance between the rod rows' inner edges")
    return ds


def _attrs(scene, c, numerics, steps, rec, win, out, control, total_steps, wall) -> dict:
    meas = np.array(win["steady"], bool)
    u_bins = None
    if meas.any():
        w_of = np.array(rec.window_of)
        sel = np.nonzero(w_of >= 0)[0]
        y = np.concatenate([rec.moves[k][1] for k in sel])
        dx = np.concatenate([rec.moves[k][2] for k in sel])
        u_bins = window_profile(y, dx, rec.ds, c.half_width, 1.0)
    pressure = float(np.mean(np.array(win["pressure"])[1:]))
    inertial = (float(np.nanmax(np.abs(np.diff(u_bins))) * c.plate_speed
                      / math.sqrt(max(pressure, 1e-12))) if u_bins is not None else math.nan)
    t_step = float(out["wall_seconds"])
    return {
        "title": f"chuteflow DEM run {scene.id}",
        "width": scene.width, "half_width": scene.half_width, "tilt_deg": 0.0,
        "seed": scene.seed, "variant": scene.variant, "column": scene.column,
        "engine": ENGINE, "n_grains": int(out["n_grains"]), "plate_speed": c.plate_speed,
        "dt": numerics.dt, "steps_per_sample": steps,
        "sample_interval_travel": rec.ds, "window_travel": c.window_travel,
        "band_h_lo": 0.0, "band_h_hi": c.length, "periodic_length": c.length,
        "column_height": c.length, "area_fraction_packed": math.nan,
        "lid_force": 0.0, "lid_force_initial": 0.0, "lid_servo_gain": 0.0,
        "lid_k_mu_eff": math.nan, "gravity_scale": 1.0,
        "steady": int(meas.any()), "steady_travel": c.settle_travel,
        "n_steady_resets": 0, "jammed": 0, "total_travel": float(rec.diag["travel"][-1]),
        "n_windows_measured": int(meas.sum()), "inertial_number": inertial,
        "band_pressure_sim_units": pressure, "steps": total_steps,
        "stepping_seconds": t_step, "steps_per_second": total_steps / t_step,
        "grain_steps_per_second": total_steps * int(out["n_grains"]) / t_step,
        "overhead_fraction": (wall - t_step) / wall,
        "grain_density_g_cm3": GRAIN_DENSITY_G_CM3, "grain_diameter_mm": GRAIN_DIAMETER_MM,
        "flux_note": "the flux is held at 1 by a constraint (fix momentum), not measured",
        **control,
    }


def run(scene_id: str, cfg: dict, out_path: str, log=sys.stderr) -> None:
    """I/O edge of a periodic scene's simulate stage (no packing: the cell fills itself)."""
    t0 = time.perf_counter()
    scene = Scene.parse(scene_id)
    ds = run_periodic(scene, cfg["physics"], cfg["simulate"], log)
    ds.attrs.update(provenance("simulate", cfg, time.perf_counter() - t0,
                               scene=scene.as_dict(), packing="none (periodic column)"))
    write_dataset(ds, out_path)
