"""Simulate stage: plate-driven quasi-static flow of one scene, sampled in steady state.

The bottom plate descends at constant speed V; in "lid" columns a frictionless lid
presses the top with the saturated Janssen stress.  The measured band is fixed in
the plate's frame, far from plate and lid.  Steady state is declared by the data:
after `min_travel` of plate travel, a window is steady when the flux condition
(paper eq. 1, mass-weighted mean relative displacement = 1) holds within
`steady_flux_tol` and its velocity profile agrees with the previous window's
within `steady_profile_tol`.  A measured window whose flux is off by more than
`steady_loss_tol` withdraws steady state, and so does (under a lid) a whole column
that stops following the plate; steady state must then be shown again.  A column
whose top stands still for 3 windows while the plate recedes has arched and jammed
(grains resting on the plate would otherwise look like a steady plug): the run ends,
flagged `jammed`.  The run stops once `measure_windows` consecutive windows have
been measured from steady onset, or at `max_travel` (then flagged unsteady).

Inside: `SteadyMonitor` (the steady / lost / jammed state machine, fed window statistics),
`LidServo` (the lid load brought to the plate's reaction while not measuring),
`PrecisionTarget` (measure until a stated standard error), `Recorder` and
`WindowAccumulator` (what a sample and a window leave behind), `RunState` and `Checkpoint`
(everything a run changes, saved atomically at window ends so a killed run resumes),
`build_dataset` (the run file, from the RUN_VARIABLES table).  Reads a packing, writes
results/runs/{scene}.nc; config sections physics and simulate.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import pickle
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from . import column, dem
from .config import code_version
from .io import atomic_path, open_dataset, provenance, var, write_dataset
from .scene import Scene

GRAIN_DENSITY_G_CM3 = 2.7   # aluminium rods (paper section II), for re-dimensionalising
GRAIN_DIAMETER_MM = 2.5


def window_profile(y, dx, travel, half_width, bin_width):
    """Binned relative displacement u(y) = <dx>/dX of grains (paper section II)."""
    edges = np.arange(-half_width, half_width + 1e-9, bin_width)
    idx = np.clip(np.digitize(y, edges) - 1, 0, len(edges) - 2)
    n = np.bincount(idx, minlength=len(edges) - 1)
    s = np.bincount(idx, weights=dx, minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return s / np.maximum(n, 1) / travel * np.where(n > 0, 1.0, np.nan)


def lid_force(half_width: float, area_fraction: float, janssen_k_mu: float,
              tilt_deg: float = 0.0) -> float:
    """Force on the lid giving the saturated Janssen stress sigma_x = b cos(theta) / (K mu_w).

    In rho_bulk g d units the saturated along-channel stress of a slot of half-width b
    is b / (K mu_w) (so that the across-channel stress is eq. 3's b / tan(delta)); in a
    tilted bin only g cos(theta) drives the column along the walls (eq. 7), so the
    saturated stress scales with cos(theta).  In simulation units rho_bulk =
    area_fraction (grain density 1).
    """
    return (half_width * math.cos(math.radians(tilt_deg)) / janssen_k_mu
            * area_fraction * 2.0 * half_width)


class LidServo:
    """Brings the lid load to the column's own saturated Janssen stress (issue 13).

    In a column at saturation the walls carry the whole weight and the plate pushes back
    exactly the lid's load; with an under-loaded lid the stress still grows towards the
    plate (and over-loaded, falls), over a Janssen length b/(K mu) that at 2b = 44 is
    comparable with the margins.  Fixed-point iteration F <- F + gain (F_plate - F) at
    window ends converges by exp(-H K mu / b) per step (H: column height) for gain 1.
    `balance_tol`: steady state needs |F_plate / F - 1| within it."""

    def __init__(self, force: float, gain: float, balance_tol: float, max_change: float):
        self.force, self.gain, self.balance_tol = float(force), float(gain), float(balance_tol)
        self.max_change = float(max_change)

    @classmethod
    def from_params(cls, q: dict | None, force: float) -> "LidServo | None":
        if not q or not q.get("gain", 0.0):
            return None
        return cls(force, q["gain"], q["balance_tol"], q.get("max_change", 0.5))

    @property
    def active(self) -> bool:
        return self.gain > 0.0

    def balanced(self, plate_load: float) -> bool:
        return abs(plate_load / self.force - 1.0) <= self.balance_tol

    def update(self, plate_load: float) -> float:
        step = self.gain * (plate_load - self.force)
        lim = self.max_change * self.force  # one noisy window must not throw the lid off
        self.force += float(np.clip(step, -lim, lim))
        return self.force


class PrecisionTarget:
    """Measure until a stated precision (issue 15): the run keeps measuring windows until
    the standard errors of its own beta and u(y), from the window-to-window scatter
    (consecutive 10-d windows are uncorrelated, lag-1 0.02), reach its share of the
    target, capped by max_travel.  Targets of 0 are off."""

    def __init__(self, q: dict | None, half_width: float, symmetric: bool, y_bins):
        q = q or {}
        self.beta_target = float(q.get("run_beta_se", 0.0))
        self.u_target = float(q.get("run_u_se", 0.0))
        self.b, self.symmetric, self.y = half_width, symmetric, np.asarray(y_bins)
        self.reset()

    @property
    def active(self) -> bool:
        return self.beta_target > 0 or self.u_target > 0

    def reset(self) -> None:
        """Steady state was lost: the windows measured so far no longer count."""
        self.betas: list[float] = []
        self.profiles: list[np.ndarray] = []

    def add(self, profile: np.ndarray) -> None:
        from .shearzone import FitError, fit_shear_zone

        self.profiles.append(profile)
        if self.beta_target > 0:
            try:
                self.betas.append(fit_shear_zone(self.y, profile, self.b, None,
                                                 self.symmetric)["beta"])
            except FitError:
                self.betas.append(math.nan)

    def reached(self) -> dict:
        m = len(self.profiles)
        beta_se = u_se = math.inf
        if m >= 2:
            b = np.array(self.betas, float)
            b = b[np.isfinite(b)]
            if len(b) >= 2:
                beta_se = float(np.std(b, ddof=1) / math.sqrt(len(b)))
            with np.errstate(invalid="ignore"):
                u_se = float(np.sqrt(np.nanmean(np.nanvar(np.array(self.profiles), axis=0,
                                                          ddof=1))) / math.sqrt(m))
        ok = ((self.beta_target <= 0 or beta_se <= self.beta_target)
              and (self.u_target <= 0 or u_se <= self.u_target))
        return {"beta_se": beta_se, "u_se": u_se, "met": ok, "windows": m}

    def windows_needed(self) -> int:
        """Measured windows the targets need, from the scatter so far (1/sqrt(m) law)."""
        r = self.reached()
        m = max(r["windows"], 1)
        need = m
        for se, target in ((r["beta_se"], self.beta_target), (r["u_se"], self.u_target)):
            if target > 0 and np.isfinite(se):
                need = max(need, int(math.ceil(m * (se / target) ** 2)))
            elif target > 0:
                need = max(need, m + 2)
        return need


WIDE_TOP_LEVEL = ("plate_speed",)


def scene_params(sim: dict, width: float, n_seeds: int = 1, column: str = "lid") -> dict:
    """The simulate section one scene runs with: wide bins (2b >= wide_numerics.min_width)
    take `wide_numerics` over `numerics` (the lid stress grows with b, so contacts need a
    smaller dt, and the same inertial number allows a faster plate); `plate_speed` there
    replaces the section's.  Free-surface columns then take `full_numerics` (their start,
    the whole column set moving at once, overlaps more).  The `wide_numerics` and
    `full_numerics` keys themselves are dropped, so a change to one reruns only the scenes
    it applies to."""
    out = {k: v for k, v in sim.items() if k not in ("wide_numerics", "full_numerics")}
    wide = sim.get("wide_numerics")
    if wide and width >= wide["min_width"]:
        out["numerics"] = {**out["numerics"],
                           **{k: v for k, v in wide.items()
                              if k != "min_width" and k not in WIDE_TOP_LEVEL}}
        out.update({k: wide[k] for k in WIDE_TOP_LEVEL if k in wide})
    full = sim.get("full_numerics")
    if full and column == "full":
        out["numerics"] = {**out["numerics"], **full}
    prec = out.get("precision")
    if prec and (prec.get("beta_se", 0) > 0 or prec.get("u_se", 0) > 0):
        # each of n independent seeds needs sqrt(n) x the combined standard error
        share = math.sqrt(max(int(n_seeds), 1))
        out["precision"] = {**prec, "run_beta_se": prec["beta_se"] * share,
                            "run_u_se": prec["u_se"] * share, "n_seeds": int(n_seeds)}
    return out


@dataclass(frozen=True)
class Schedule:
    """When to sample and where windows end, in plate travel (d)."""
    steps_per_sample: int
    sample_travel: float
    samples_per_window: int
    window_travel: float
    record_from: float       # grain/contact records start one window before min_travel
    total_samples: int       # up to max_travel
    expected_travel: float   # run length if steady at min_travel (for the progress ETA)

    @classmethod
    def from_params(cls, p: dict, plate_speed: float, dt: float) -> "Schedule":
        steps = max(1, int(round(p["sample_travel"] / (plate_speed * dt))))
        sample_travel = steps * plate_speed * dt
        per_window = max(2, int(round(p["window_travel"] / sample_travel)))
        window_travel = per_window * sample_travel
        return cls(steps, sample_travel, per_window, window_travel,
                   max(0.0, p["min_travel"] - window_travel),
                   int(math.ceil(float(p["max_travel"]) / sample_travel)),
                   p["min_travel"] + (p["measure_windows"] + 1) * window_travel)


@dataclass(frozen=True)
class WindowStats:
    """What the steady-state monitor needs of one finished window."""
    start: float          # plate travel at the window's start (d)
    end: float            # plate travel at its end (d)
    flux: float           # band flux, eq. 1 (1 in steady state)
    change: float         # mean |u_k(y) - u_{k-1}(y)| against the previous window
    flux_all: float       # whole-column relative velocity (1: it follows the plate)
    top_speed: float      # speed of the column top over the plate speed
    lid_balanced: bool = True  # the lid servo's balance (always True without a servo)


@dataclass(frozen=True)
class Verdict:
    measuring: bool   # the window counts as measured in steady state
    lost: bool        # steady state was withdrawn at this window
    done: bool        # enough windows measured: stop
    jammed: bool      # the column has arched: stop, flagged


class SteadyMonitor:
    """Steady-state / loss / jam state machine of one run, fed window by window.

    States: transient -> steady (onset: after `min_travel`, the flux averaged with the
    previous window within `steady_flux_tol` of eq. 1, the profile within
    `steady_profile_tol` of the previous window, a closed column following the plate and
    the lid balanced) -> done after `measure_windows` steady windows.  A steady window
    whose own flux is off by more than `steady_loss_tol` (or a closed column that stops
    following the plate) withdraws steady state: the windows measured so far are
    un-flagged and onset must be shown again.  Independently, a column top slower than
    `jam_top_speed` for `jam_windows` windows after `min_travel` has jammed."""

    def __init__(self, p: dict, closed: bool):
        self.min_travel = float(p["min_travel"])
        self.flux_tol, self.profile_tol = p["steady_flux_tol"], p["steady_profile_tol"]
        self.loss_tol, self.measure_windows = p["steady_loss_tol"], int(p["measure_windows"])
        self.jam_top_speed, self.jam_windows = p["jam_top_speed"], int(p["jam_windows"])
        self.closed = closed
        self.flags: list[int] = []    # per window: 1 if measured in steady state
        self.fluxes: list[float] = []
        self.onset = math.nan          # plate travel at the first steady window's start
        self.n_measured = self.n_resets = self.n_jam = 0
        self.jammed = False

    @property
    def steady(self) -> bool:
        return not math.isnan(self.onset)

    def window(self, w: WindowStats) -> Verdict:
        # single windows scatter by a few percent (intermittent slips of the whole
        # column): onset uses the flux over this and the previous window
        flux2 = 0.5 * (w.flux + self.fluxes[-1]) if self.fluxes else w.flux
        follows = abs(w.flux_all - 1.0) <= self.loss_tol if self.closed else True
        slow = w.end >= self.min_travel and w.top_speed < self.jam_top_speed
        self.n_jam = self.n_jam + 1 if slow else 0
        steady_now = (w.start >= self.min_travel - 1e-9 and abs(flux2 - 1.0) <= self.flux_tol
                      and w.change <= self.profile_tol and follows and w.lid_balanced)
        lost = self.steady and (abs(w.flux - 1.0) > self.loss_tol or not follows)
        if lost:
            for j in range(len(self.flags) - self.n_measured, len(self.flags)):
                self.flags[j] = 0
            self.onset, self.n_measured = math.nan, 0
            self.n_resets += 1
            steady_now = False
        if not self.steady and steady_now:
            self.onset = w.start
        measuring = self.steady
        self.n_measured += int(measuring)
        self.flags.append(int(measuring))
        self.fluxes.append(w.flux)
        done = self.n_measured >= self.measure_windows
        self.jammed = not done and self.n_jam >= self.jam_windows
        return Verdict(measuring, lost, done, self.jammed)


class WindowAccumulator:
    """Per-sample band statistics of the current window, reduced when the window ends."""

    def __init__(self, half_width: float, sched: Schedule, bin_width: float):
        self.b, self.sched, self.bin_width = half_width, sched, bin_width
        self.profiles: list[np.ndarray] = []
        self._clear()

    def _clear(self):
        self.moves, self.pressure, self.plate = [], [], []

    def add(self, y_mid, dx, mass, pressure: float, plate_load: float) -> None:
        self.moves.append((y_mid, dx, mass))
        self.pressure.append(pressure)
        self.plate.append(plate_load)

    def close(self) -> dict:
        """Flux (eq. 1), profile change against the previous window, mean pressure and
        plate load; starts the next window."""
        yy, dd, mm = (np.concatenate([w[i] for w in self.moves]) for i in range(3))
        st = self.sched.sample_travel
        flux = float(np.sum(mm * dd) / (np.sum(mm) * st))
        prof = window_profile(yy, dd, st, self.b, self.bin_width)
        change = (float(np.nanmean(np.abs(prof - self.profiles[-1])))
                  if self.profiles else math.inf)
        self.profiles.append(prof)
        out = {"flux": flux, "change": change, "pressure": float(np.mean(self.pressure)),
               "plate_load": float(np.mean(self.plate))}
        self._clear()
        return out


class Recorder:
    """Grain records and contact records of the measured band, sample by sample."""

    GRAIN = ("sample", "grain", "x", "y", "dx", "dy", "vx", "vy", "omega")
    CONTACT = ("sample", "a", "partner", "fx", "fy", "ax", "ay", "lx", "ly", "overlap")

    def __init__(self):
        self.rec = {k: [] for k in self.GRAIN}
        self.con = {k: [] for k in self.CONTACT}

    def add(self, s_id: int, idx, st: dict, st_prev: dict, dxs, ct: dict, geo: dict) -> None:
        rec, con = self.rec, self.con
        rec["sample"].append(np.full(len(idx), s_id, np.int32))
        rec["grain"].append(idx.astype(np.int32))
        for key in ("x", "y", "vx", "vy", "omega"):
            rec[key].append(st[key][idx].astype(np.float32))
        rec["dx"].append(dxs[idx].astype(np.float32))
        rec["dy"].append((st["y"] - st_prev["y"])[idx].astype(np.float32))
        sel = np.nonzero(geo["in_band"])[0]
        con["sample"].append(np.full(len(sel), s_id, np.int32))
        con["a"].append(ct["a"][sel])
        con["partner"].append(ct["partner"][sel])
        for key, arr in (("fx", ct["fx"]), ("fy", ct["fy"]), ("ax", geo["ax"]),
                         ("ay", geo["ay"]), ("lx", geo["lx"]), ("ly", geo["ly"]),
                         ("overlap", ct["overlap"])):
            con[key].append(arr[sel].astype(np.float32))

    def arrays(self) -> tuple[dict, dict]:
        cat = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in self.rec.items()}
        ccat = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in self.con.items()}
        return cat, ccat


def contact_geometry(st: dict, ct: dict, band: np.ndarray) -> dict:
    """Branch vectors (centre a minus centre b, or minus the contact point for walls,
    plate and lid) and which contacts touch the band."""
    a, partner_id = ct["a"], ct["partner"]
    partner = np.maximum(partner_id, 0)
    ax, ay = st["x"][a], st["y"][a]
    lx = np.where(partner_id >= 0, ax - st["x"][partner], ax - ct["cx"])
    ly = np.where(partner_id >= 0, ay - st["y"][partner], ay - ct["cy"])
    return {"ax": ax, "ay": ay, "lx": lx, "ly": ly,
            "in_band": band[a] | ((partner_id >= 0) & band[partner]),
            "both_in_band": band[a] & ((partner_id < 0) | band[partner])}


class Checkpoint:
    """The full state of a run at its last window end (grains, velocities, spins, plate,
    lid and servo, records, diagnostics and the steady-state monitor; see
    dem.Chute.__getstate__), pickled atomically to a hidden file beside the run's output.  A rerun of a
    killed job resumes from it and loses at most one window of work.  A checkpoint written
    with other settings (fingerprint) or unreadable is discarded, never used.  The resumed
    run continues from the same state, but without Chipmunk's cached contact impulses (its
    warm start): the continuation is statistically equivalent, not bit-identical
    (tests/test_resume.py)."""

    def __init__(self, path: str | Path, fingerprint: str):
        self.path, self.fingerprint = Path(path), fingerprint

    @classmethod
    def for_output(cls, out_path: str | Path, *identity) -> "Checkpoint":
        out = Path(out_path)
        blob = json.dumps(identity, sort_keys=True, default=str).encode()
        return cls(out.with_name(f".{out.name}.checkpoint"), hashlib.sha256(blob).hexdigest())

    def save(self, state: "RunState") -> None:
        with atomic_path(self.path) as tmp, open(tmp, "wb") as fh:
            pickle.dump({"fingerprint": self.fingerprint, "state": state}, fh,
                        protocol=pickle.HIGHEST_PROTOCOL)

    def load(self, log=sys.stderr) -> "RunState | None":
        if not self.path.exists():
            return None
        try:
            with open(self.path, "rb") as fh:
                saved = pickle.load(fh)
        except Exception as exc:  # noqa: BLE001 - a damaged checkpoint is discarded, never trusted
            print(f"[simulate] checkpoint {self.path} unreadable ({type(exc).__name__}); "
                  "starting afresh", file=log, flush=True)
            self.remove()
            return None
        if saved.get("fingerprint") != self.fingerprint:
            print(f"[simulate] checkpoint {self.path} was written with other settings; "
                  "starting afresh", file=log, flush=True)
            self.remove()
            return None
        return saved["state"]

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)


@dataclass
class RunState:
    """Everything a run changes as it goes: what a checkpoint saves."""
    chute: dem.Chute
    servo: LidServo | None
    monitor: SteadyMonitor
    recorder: Recorder
    acc: WindowAccumulator
    precision: PrecisionTarget
    column: column.ColumnAccumulator
    diag: dict
    win: dict
    st_prev: dict
    top_prev: float
    t_step: float = 0.0   # seconds spent in space.step
    k: int = 0            # samples done
    wall: float = 0.0     # wall seconds of earlier (killed) attempts


def _new_state(setup: dict, p: dict, b: float) -> RunState:
    chute = setup["chute"]
    monitor = SteadyMonitor(p, closed=chute.lid is not None)
    win = {k: [] for k in WINDOW_KEYS}
    win["steady"] = monitor.flags
    st = chute.state()
    top = chute.lid_x if chute.lid is not None else float(np.min(st["x"] - setup["radius"]))
    bins = np.arange(-b, b + 1e-9, p["steady_bin_width"])
    precision = PrecisionTarget(p.get("precision"), b, setup["tilt_deg"] == 0,
                                0.5 * (bins[1:] + bins[:-1]))
    return RunState(chute, setup["servo"], monitor, Recorder(),
                    WindowAccumulator(b, setup["schedule"], p["steady_bin_width"]), precision,
                    column.ColumnAccumulator(setup["grid"]), {k: [] for k in DIAG_KEYS}, win, st, top)


def run_scene(scene: Scene, packing: xr.Dataset, physics_p: dict, p: dict,
              log=sys.stderr, checkpoint: Checkpoint | None = None) -> xr.Dataset:
    """Drive one scene until `measure_windows` steady windows (or max_travel / a jam);
    returns the run dataset (records, per-sample and per-window diagnostics, attrs).
    With a `checkpoint`, the state is saved at every window end and a saved state is
    resumed from."""
    t_wall0 = time.perf_counter()
    if abs(float(packing.attrs["width"]) - scene.width) > 1e-9:
        raise ValueError(f"packing width {packing.attrs['width']} does not match scene {scene.id}")
    setup = _setup(scene, packing, physics_p, p)
    sched, where = setup["schedule"], scene.id
    rs = checkpoint.load(log) if checkpoint is not None else None
    if rs is not None:
        setup.update(chute=rs.chute, servo=rs.servo)
        print(f"[simulate {where}] resuming from its checkpoint at plate travel "
              f"{rs.k * sched.sample_travel:.2f} d ({len(rs.win['start'])} windows done)",
              file=log, flush=True)
    else:
        rs = _new_state(setup, p, scene.half_width)
    k0, last_log = rs.k, time.perf_counter()
    for k in range(k0 + 1, sched.total_samples + 1):
        rs.k = k
        travel, st, flux_inst, tag = _sample(rs, setup, p, where)
        if k % sched.samples_per_window == 0:
            verdict = _end_window(rs, setup, p, scene, travel, st, tag, log)
            if checkpoint is not None and not (verdict.done or verdict.jammed):
                # the saved state carries the wall time spent so far, this attempt included
                checkpoint.save(dataclasses.replace(
                    rs, wall=rs.wall + time.perf_counter() - t_wall0))
            if verdict.done or verdict.jammed:
                break
        now = time.perf_counter()
        if now - last_log >= p["progress_seconds"] or k == k0 + 1:
            _progress(where, travel, flux_inst, rs.monitor, sched, p, setup["V"], rs.chute, k,
                      rs.t_step, log, rs.precision)
            last_log = now
    wall = rs.wall + time.perf_counter() - t_wall0
    monitor, t_step = rs.monitor, rs.t_step
    steady = monitor.steady and not monitor.jammed
    steps = k * sched.steps_per_sample
    print(f"[simulate {where}] done: travel {travel:.2f} d, steady "
          f"{'from %.1f d' % monitor.onset if steady else 'NOT reached'}, {steps} steps in "
          f"{wall:.1f} s ({steps / t_step:,.0f} steps/s stepping)", file=log, flush=True)
    cat, ccat = rs.recorder.arrays()
    attrs = _run_attrs(scene, setup, sched, monitor, rs.win, rs.acc.profiles, p, rs.chute,
                       dict(travel=travel, steps=steps, t_step=t_step, wall=wall))
    if rs.precision.active:
        reached = rs.precision.reached()
        attrs.update(precision_target_beta_se=rs.precision.beta_target,
                     precision_target_u_se=rs.precision.u_target,
                     precision_beta_se=reached["beta_se"], precision_u_se=reached["u_se"],
                     precision_met=int(reached["met"]),
                     precision_capped=int(not reached["met"] and steady))
        if not reached["met"]:
            print(f"[simulate {where}] PRECISION NOT REACHED within max_travel "
                  f"{p['max_travel']:g} d: beta se {reached['beta_se']:.3f} d (target "
                  f"{rs.precision.beta_target:g}), u se {reached['u_se']:.4f} (target "
                  f"{rs.precision.u_target:g})", file=log, flush=True)
    ds = build_dataset(setup["radius"], rs.chute.mass, rs.diag, cat, ccat, rs.win, attrs)
    return add_column_variables(ds, rs.column, setup["grid"])


def _sample(rs: RunState, setup: dict, p: dict, where: str):
    """Step to the next sample; guards, per-sample diagnostics, band statistics, records."""
    chute, sched, mass = rs.chute, setup["schedule"], rs.chute.mass
    h_lo, h_hi = setup["h_lo"], setup["h_hi"]
    t0 = time.perf_counter()
    vx_before = chute.step_keep_last(sched.steps_per_sample)
    rs.t_step += time.perf_counter() - t0
    travel = rs.k * sched.sample_travel
    st, ct = chute.state(), chute.contacts()
    tag = f"simulate {where} (t={chute.time:.1f}, plate travel {travel:.2f} d)"
    d = dem.check_state(st, ct, chute, tag, overlap_max=p["overlap_max"],
                        ke_max=p["ke_max"], x_top=chute.lid_x)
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
    band_area = 2 * setup["half_width"] * (h_hi - h_lo)
    rs.acc.add(y_mid, dxs[idx], mass[idx],
               float(np.sum((ct["fx"] * geo["lx"] + ct["fy"] * geo["ly"])
                            [geo["both_in_band"]]) / (2 * band_area)),
               -float(np.sum(ct["fx"][ct["partner"] == dem.PLATE])))
    # the column along x and the band's force budget (chuteflow.column)
    rs.column.add(column.sample_fields(st, dxs, ct, geo, chute.plate_x, mass, setup["radius"],
                                       setup["grid"]),
                  column.band_budget(st, vx_before, ct, band, chute.plate_x, h_hi, mass,
                                     setup["gx"], chute.numerics.dt,
                                     setup["grid"]["y_edges"]))
    if travel >= sched.record_from - 1e-9:
        rs.recorder.add(len(rs.diag["travel"]) - 1, idx, st, rs.st_prev, dxs, ct, geo)
    rs.st_prev = st
    return travel, st, flux_inst, tag


def _end_window(rs: RunState, setup: dict, p: dict, scene: Scene, travel: float, st: dict,
                tag: str, log) -> Verdict:
    """Close a window: steady-state verdict, window records, lid servo, no-flow guard."""
    chute, servo, sched, where = rs.chute, rs.servo, setup["schedule"], scene.id
    w = rs.acc.close()
    rs.column.close()
    flux = w["flux"]
    # An arched (jammed) column stands still while the plate recedes, and grains
    # resting on the plate then look like a steady plug: watch the column top (lid
    # or free surface).  Under a lid, steady state also needs the whole column to
    # follow the plate (incompressible); a free-surface column may still be dilating.
    flux_all = float(np.mean(rs.diag["flux"][-sched.samples_per_window:]))
    top_now = (chute.lid_x if chute.lid is not None
               else float(np.min(st["x"] - setup["radius"])))
    top_speed = (top_now - rs.top_prev) / sched.window_travel
    rs.top_prev = top_now
    f_lid = servo.force if servo is not None else setup["f_lid"]
    verdict = rs.monitor.window(WindowStats(
        travel - sched.window_travel, travel, flux, w["change"], flux_all, top_speed,
        servo is None or servo.balanced(w["plate_load"])))
    if verdict.lost:
        print(f"[simulate {where}] steady state lost at travel {travel:.1f} d "
              f"(window flux {flux:.3f}); measuring again", file=log, flush=True)
        rs.precision.reset()
    if rs.precision.active:
        if verdict.measuring:
            rs.precision.add(rs.acc.profiles[-1])
        reached = rs.precision.reached()
        if verdict.done and not reached["met"]:
            verdict = dataclasses.replace(verdict, done=False)  # keep measuring
        if verdict.measuring:
            print(f"[simulate {where}] precision after {reached['windows']} windows: beta "
                  f"se {reached['beta_se']:.3f} d (target {rs.precision.beta_target:g}), u se "
                  f"{reached['u_se']:.4f} (target {rs.precision.u_target:g})",
                  file=log, flush=True)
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
    _no_flow_guard(travel, flux, p, scene, tag)
    if verdict.jammed:
        print(f"[simulate {where}] JAMMED: for {rs.monitor.jam_windows} windows the column "
              f"top has stood still while the plate receded (top speed {top_speed:.3f}, "
              f"whole-column flux {flux_all:.3f}: arching between the walls); stopping, "
              "the run is flagged unsteady", file=log, flush=True)
    return verdict


def _run_attrs(scene, setup, sched, monitor, win, win_profiles, p, chute, t) -> dict:
    """The run's global attributes: scene, numerics, steady-state outcome, lid, cost."""
    servo, b, V = setup["servo"], scene.half_width, setup["V"]
    inertial, pressure = _inertial_number(win, win_profiles, p["steady_bin_width"], V)
    f_lid = servo.force if servo is not None else setup["f_lid"]
    travel, steps, t_step, wall = t["travel"], t["steps"], t["t_step"], t["wall"]
    return {
        "title": f"chuteflow DEM run {scene.id}",
        "width": scene.width, "half_width": b, "tilt_deg": scene.tilt_deg,
        "seed": scene.seed, "variant": scene.variant, "column": scene.column,
        "n_grains": chute.n, "plate_speed": V, "dt": chute.numerics.dt,
        "steps_per_sample": sched.steps_per_sample,
        "sample_interval_travel": sched.sample_travel,
        "window_travel": sched.window_travel, "band_h_lo": setup["h_lo"],
        "band_h_hi": setup["h_hi"],
        "column_height": setup["column_h"], "area_fraction_packed": setup["area_fraction"],
        "lid_force": f_lid, "lid_force_initial": setup["f_lid"],
        "lid_servo_gain": servo.gain if servo is not None else 0.0,
        "lid_k_mu_eff": (p["janssen_k_mu"] * setup["f_lid"] / f_lid if f_lid > 0 else math.nan),
        "gravity_scale": setup["g_scale"],
        "steady": int(monitor.steady and not monitor.jammed),
        "steady_travel": monitor.onset,
        "n_steady_resets": monitor.n_resets, "jammed": int(monitor.jammed),
        "total_travel": travel, "n_windows_measured": int(np.sum(monitor.flags)),
        "inertial_number": inertial, "band_pressure_sim_units": pressure,
        "steps": steps, "stepping_seconds": t_step,
        "steps_per_second": steps / t_step,
        "grain_steps_per_second": steps * chute.n / t_step,
        "overhead_fraction": (wall - t_step) / wall,
        "grain_density_g_cm3": GRAIN_DENSITY_G_CM3, "grain_diameter_mm": GRAIN_DIAMETER_MM,
    }


DIAG_KEYS = ("travel", "time", "plate_x", "lid_x", "ke_mean", "overlap_max", "overlap_mean",
             "n_contacts", "flux")
WINDOW_KEYS = ("start", "end", "flux", "change", "steady", "pressure", "flux_all",
               "plate_load", "lid_force")


def _setup(scene: Scene, packing: xr.Dataset, physics_p: dict, p: dict) -> dict:
    """The chute of a scene from its packing: band position, lid (and servo), schedule."""
    physics = dem.Physics.from_params(physics_p)
    numerics = dem.Numerics.from_params(p["numerics"])
    b = scene.half_width
    radius = packing["radius"].values
    x0, y0 = packing["x"].values, packing["y"].values
    V = float(p["plate_speed"])
    area_fraction = float(packing.attrs["area_fraction"])
    column_h = float(packing.attrs["column_height"])
    margin = float(packing.attrs["measure_margin"])
    if scene.column == "lid":
        h_lo, h_hi = margin, column_h - margin
    else:  # free surface: the band at the lid scene's distance from the plate
        h_lo, h_hi = margin, margin + float(packing.attrs["measure_height"])
    top = float(np.min(x0 - radius))
    # gravity_scale g: every stress scales with g; for rigid grains at the same inertial
    # number (V ~ sqrt(g)) u(y) must not change, so a shift is numerical (issue 13)
    g_scale = float(p.get("gravity_scale", 1.0))
    gravity = (g_scale * scene.gravity[0], g_scale * scene.gravity[1])
    f_lid = (g_scale * lid_force(b, area_fraction, p["janssen_k_mu"], scene.tilt_deg)
             if scene.column == "lid" else 0.0)
    servo = LidServo.from_params(p.get("lid_servo"), f_lid) if scene.column == "lid" else None
    chute = dem.Chute(b, radius, x0, y0, gravity, physics, numerics,
                      wall_x_range=(top - 5.0, float(p["max_travel"]) + 5.0), plate_x=0.0,
                      rotation_blocked=(scene.variant == "blocked"),
                      lid_x=(top if scene.column == "lid" else None), lid_force=f_lid)
    chute.set_plate_velocity(V)
    # the column fields reach a little above the packed height (the column dilates)
    return {"chute": chute, "grid": column.grid(b, column_h + 4.0), "gx": gravity[0], "servo": servo, "radius": radius, "half_width": b,
            "tilt_deg": scene.tilt_deg,
            "h_lo": h_lo, "h_hi": h_hi,
            "V": V, "f_lid": f_lid, "g_scale": g_scale, "column_h": column_h,
            "area_fraction": area_fraction,
            "schedule": Schedule.from_params(p, V, numerics.dt)}


def _no_flow_guard(travel: float, flux: float, p: dict, scene: Scene, tag: str) -> None:
    if travel >= p["min_travel"] and flux < p["no_flow_flux"]:
        raise dem.DEMError(
            f"{tag}: no flow — the measured section moves at {flux:.2f} of the plate "
            f"speed (guard no_flow_flux = {p['no_flow_flux']}); the tilt "
            f"{scene.tilt_deg:g} deg may be beyond the flow limit 90 deg - wall "
            "friction angle, or the material has arched")


def _progress(where, travel, flux_inst, monitor, sched, p, V, chute, k, t_step, log,
              precision=None):
    """One progress line: travel against the goal, flux, steady state, rate, time left.
    With a precision target the goal counts the windows the target still needs."""
    rate = k * sched.steps_per_sample / max(t_step, 1e-9)
    windows = p["measure_windows"]
    if precision is not None and precision.active and precision.profiles:
        windows = max(windows, precision.windows_needed())
    goal = sched.expected_travel if not monitor.steady else (
        monitor.onset + windows * sched.window_travel)
    goal = min(goal, float(p["max_travel"]))
    left_steps = max(0.0, goal - travel) / (V * chute.numerics.dt)
    print(f"[simulate {where}] travel {travel:6.2f}/{goal:.1f} d "
          f"({100 * travel / goal:5.1f}%), flux {flux_inst:5.3f}, "
          f"steady {'yes @%.1f d' % monitor.onset if monitor.steady else 'no'}, "
          f"{rate:,.0f} steps/s ({rate * chute.n:,.0f} grain-steps/s), "
          f"~{left_steps / rate:,.0f} s left", file=log, flush=True)


def _inertial_number(win: dict, win_profiles: list, bin_width: float, V: float):
    """I = gamma_dot d / sqrt(P / rho_s) and the band pressure, from the measured windows."""
    meas = np.array(win["steady"], bool)
    if not meas.any():
        return math.nan, math.nan
    u_mean = np.nanmean(np.array(win_profiles)[meas], axis=0)
    grad = np.nanmax(np.abs(np.diff(u_mean))) / bin_width * V
    pressure = float(np.mean(np.array(win["pressure"])[meas]))
    return float(grad / math.sqrt(max(pressure, 1e-12))), pressure


# (name, source, key, dims, units, long_name[, dtype]) of every variable of a run file
RUN_VARIABLES = (
    ("sample_travel", "diag", "travel", "sample", "d", "plate travel at the sample"),
    ("sample_time", "diag", "time", "sample", "sqrt(d/g)", "time"),
    ("plate_x", "diag", "plate_x", "sample", "d", "plate position"),
    ("lid_x", "diag", "lid_x", "sample", "d", "lid position (NaN: no lid)"),
    ("ke_mean", "diag", "ke_mean", "sample", "rho_s g d^3", "mean kinetic energy per grain"),
    ("overlap_max", "diag", "overlap_max", "sample", "1",
     "largest contact overlap over grain diameter"),
    ("overlap_mean", "diag", "overlap_mean", "sample", "1",
     "mean contact overlap over grain diameter"),
    ("n_contacts", "diag", "n_contacts", "sample", "1", "number of contacts"),
    ("flux_all", "diag", "flux", "sample", "1",
     "mass-weighted mean relative displacement of all grains over the sample interval"),
    ("record_sample", "rec", "sample", "record", "1", "sample index of the grain record",
     np.int32),
    ("record_grain", "rec", "grain", "record", "1", "grain index", np.int32),
    ("x", "rec", "x", "record", "d", "grain centre along the channel"),
    ("y", "rec", "y", "record", "d", "grain centre across the channel"),
    ("dx", "rec", "dx", "record", "d", "displacement along x since the previous sample"),
    ("dy", "rec", "dy", "record", "d", "displacement along y since the previous sample"),
    ("vx", "rec", "vx", "record", "sqrt(g d)", "grain velocity along x"),
    ("vy", "rec", "vy", "record", "sqrt(g d)", "grain velocity along y"),
    ("omega", "rec", "omega", "record", "sqrt(g/d)", "grain angular velocity"),
    ("contact_sample", "con", "sample", "contact", "1", "sample index of the contact", np.int32),
    ("contact_a", "con", "a", "contact", "1", "grain index of body a", np.int32),
    ("contact_b", "con", "partner", "contact", "1",
     "grain index of body b, or -1 wall, -2 plate, -3 lid", np.int32),
    ("fx", "con", "fx", "contact", "rho_s g d^2", "contact force on a from b, x"),
    ("fy", "con", "fy", "contact", "rho_s g d^2", "contact force on a from b, y"),
    ("ax", "con", "ax", "contact", "d", "centre of grain a, x"),
    ("ay", "con", "ay", "contact", "d", "centre of grain a, y"),
    ("lx", "con", "lx", "contact", "d",
     "branch vector x: centre a minus centre b (or minus contact point)"),
    ("ly", "con", "ly", "contact", "d",
     "branch vector y: centre a minus centre b (or minus contact point)"),
    ("overlap", "con", "overlap", "contact", "d", "contact overlap"),
    ("window_start", "win", "start", "window", "d", "plate travel at window start"),
    ("window_end", "win", "end", "window", "d", "plate travel at window end"),
    ("window_flux", "win", "flux", "window", "1",
     "flux condition eq. 1: mass-weighted mean u in the measured band"),
    ("window_change", "win", "change", "window", "1",
     "mean |u_k(y) - u_{k-1}(y)| against the previous window"),
    ("window_steady", "win", "steady", "window", "flag",
     "1: window measured in steady state (from steady onset on)", np.int8),
    ("window_flux_all", "win", "flux_all", "window", "1",
     ("mean relative velocity of the whole column (1: it follows the plate; well below 1: "
      "jammed)")),
    ("window_pressure", "win", "pressure", "window", "rho_s g d",
     "virial contact pressure in the measured band"),
    ("window_plate_load", "win", "plate_load", "window", "rho_s g d^2",
     "mean force of the plate on the column (along -x)"),
    ("window_lid_force", "win", "lid_force", "window", "rho_s g d^2",
     "force pressing the lid during the window (0: no lid)"),
)


def build_dataset(radius, mass, diag: dict, rec: dict, con: dict, win: dict,
                  attrs: dict) -> xr.Dataset:
    """The run file, from the per-sample, record, contact and window tables."""
    src = {"diag": diag, "rec": rec, "con": con, "win": win}
    data = {
        "radius": var(radius, ("grain",), "d", "grain radius"),
        "mass": var(mass, ("grain",), "rho_s d^2", "grain mass (2D, grain density 1)"),
    }
    for name, source, key, dim, units, long_name, *dtype in RUN_VARIABLES:
        values = src[source][key]
        values = np.asarray(values).astype(dtype[0]) if dtype else np.array(values)
        data[name] = var(values, (dim,), units, long_name)
    coords = {
        "grain": var(np.arange(len(radius)), ("grain",), "1", "grain index"),
        "sample": var(np.arange(len(diag["travel"])), ("sample",), "1", "sample index"),
        "window": var(np.arange(len(win["start"])), ("window",), "1", "window index"),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


COLUMN_VARIABLES = (
    # (name, key, dims, units, long_name); cell fields are window means of per-sample sums
    ("column_sxx_sum", "sxx", ("window", "h_slice", "y_cell"), "rho_s g d^3",
     "sum of f_x l_x over contacts with their midpoint in the cell (sample mean)"),
    ("column_syy_sum", "syy", ("window", "h_slice", "y_cell"), "rho_s g d^3",
     "sum of f_y l_y over contacts with their midpoint in the cell (sample mean)"),
    ("column_sxy_sum", "sxy", ("window", "h_slice", "y_cell"), "rho_s g d^3",
     "sum of (f_x l_y + f_y l_x)/2 over contacts with their midpoint in the cell (sample mean)"),
    ("column_area", "area", ("window", "h_slice", "y_cell"), "rho_s d^2",
     "area of the grains with their centre in the cell (sample mean)"),
    ("column_mass", "mass", ("window", "h_slice", "y_cell"), "rho_s d^2",
     "mass of the grains with their centre in the cell (sample mean)"),
    ("column_mdx", "mdx", ("window", "h_slice", "y_cell"), "rho_s d^3",
     "sum of m dx since the previous sample over grains in the cell (sample mean)"),
    ("column_count", "count", ("window", "h_slice", "y_cell"), "1",
     "grains with their centre in the cell (sample mean)"),
    ("column_wall_fx", "wall_fx", ("window", "h_slice"), "rho_s g d^2",
     "force of the walls along x on the grains of the slice (sample mean)"),
    ("column_wall_fy", "wall_fy", ("window", "h_slice"), "rho_s g d^2",
     "|force| of the walls across the channel on the grains of the slice (sample mean)"),
    ("budget_weight", "weight", ("window",), "rho_s g d^2",
     "weight of the band's grains along x (sample mean)"),
    ("budget_wall", "wall", ("window",), "rho_s g d^2",
     "force of the walls along x on the band's grains (sample mean)"),
    ("budget_upper", "upper", ("window",), "rho_s g d^2",
     "force along x across the band's upper cut (from grains above it, lid side)"),
    ("budget_lower", "lower", ("window",), "rho_s g d^2",
     "force along x across the band's lower cut (from grains below it, plate side)"),
    ("budget_other", "other", ("window",), "rho_s g d^2",
     "force along x of plate and lid on band grains (0 with margins)"),
    ("budget_inertia", "inertia", ("window",), "rho_s g d^2",
     "band momentum change along x over the sample's last step / dt (sample mean)"),
    ("budget_upper_y", "y_upper", ("window", "y_cell"), "rho_s g d^2",
     "force along x across the band's upper cut, per cell across the channel"),
    ("budget_lower_y", "y_lower", ("window", "y_cell"), "rho_s g d^2",
     "force along x across the band's lower cut, per cell across the channel"),
    ("budget_wall_lower_y", "y_wall_lower", ("window", "y_cell"), "rho_s g d^2",
     "force of the wall y = -b along x on band grains (in the cell next to it)"),
    ("budget_wall_upper_y", "y_wall_upper", ("window", "y_cell"), "rho_s g d^2",
     "force of the wall y = +b along x on band grains (in the cell next to it)"),
    ("column_samples", "n_samples", ("window",), "1", "samples in the window"),
)


def add_column_variables(ds: xr.Dataset, acc: "column.ColumnAccumulator",
                         g: dict) -> xr.Dataset:
    """The column fields and the band budget (chuteflow.column) of every window."""
    he, ye = g["h_edges"], g["y_edges"]
    for name, key, dims, units, long_name in COLUMN_VARIABLES:
        ds[name] = var(np.array(acc.windows[key], float).reshape(-1, *(
            {"h_slice": len(he) - 1, "y_cell": len(ye) - 1}[d] for d in dims[1:])),
            dims, units, long_name)
    ds = ds.assign_coords(
        h_slice=var(0.5 * (he[1:] + he[:-1]), ("h_slice",), "d",
                    "height above the plate (slice centre)"),
        y_cell=var(0.5 * (ye[1:] + ye[:-1]), ("y_cell",), "d",
                   "position across the channel (cell centre)"))
    ds.attrs["column_slice"] = float(column.SLICE)
    return ds


def checkpoint_for(out_path, scene: Scene, cfg: dict, packing: xr.Dataset) -> Checkpoint:
    """The run's checkpoint, fingerprinted by scene, settings, packing and the simulate
    stage's code version: a run killed, then resumed after a code edit, must not continue
    state made by other code."""
    return Checkpoint.for_output(out_path, scene.id, cfg["physics"], cfg["simulate"],
                                 packing.attrs.get("title"), int(packing.sizes["grain"]),
                                 code_version("simulate"))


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
