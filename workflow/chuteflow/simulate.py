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
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np
import xarray as xr

from . import dem
from .io import open_dataset, provenance, var, write_dataset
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


WIDE_TOP_LEVEL = ("plate_speed",)


def scene_params(sim: dict, width: float) -> dict:
    """The simulate section one scene runs with: wide bins (2b >= wide_numerics.min_width)
    take `wide_numerics` over `numerics` (the lid stress grows with b, so contacts need a
    smaller dt, and the same inertial number allows a faster plate); `plate_speed` there
    replaces the section's.  The `wide_numerics` key itself is dropped, so a change to it
    reruns only the scenes it applies to."""
    out = {k: v for k, v in sim.items() if k != "wide_numerics"}
    wide = sim.get("wide_numerics")
    if wide and width >= wide["min_width"]:
        out["numerics"] = {**out["numerics"],
                           **{k: v for k, v in wide.items()
                              if k != "min_width" and k not in WIDE_TOP_LEVEL}}
        out.update({k: wide[k] for k in WIDE_TOP_LEVEL if k in wide})
    return out


def run_scene(scene: Scene, packing: xr.Dataset, physics_p: dict, p: dict,
              log=sys.stderr) -> xr.Dataset:
    t_wall0 = time.perf_counter()
    physics = dem.Physics.from_params(physics_p)
    numerics = dem.Numerics.from_params(p["numerics"])
    b = scene.half_width
    if abs(float(packing.attrs["width"]) - scene.width) > 1e-9:
        raise ValueError(f"packing width {packing.attrs['width']} does not match scene {scene.id}")
    radius = packing["radius"].values
    x0, y0 = packing["x"].values, packing["y"].values
    V = float(p["plate_speed"])
    dt = numerics.dt
    area_fraction = float(packing.attrs["area_fraction"])
    column_h = float(packing.attrs["column_height"])
    margin = float(packing.attrs["measure_margin"])
    if scene.column == "lid":
        h_lo, h_hi = margin, column_h - margin
    else:
        mid, half = 0.5 * column_h, 0.5 * float(packing.attrs["measure_height"])
        h_lo, h_hi = mid - half, mid + half
    top = float(np.min(x0 - radius))
    max_travel = float(p["max_travel"])
    f_lid = (lid_force(b, area_fraction, p["janssen_k_mu"], scene.tilt_deg)
             if scene.column == "lid" else 0.0)
    chute = dem.Chute(b, radius, x0, y0, scene.gravity, physics, numerics,
                      wall_x_range=(top - 5.0, max_travel + 5.0), plate_x=0.0,
                      rotation_blocked=(scene.variant == "blocked"),
                      lid_x=(top if scene.column == "lid" else None), lid_force=f_lid)
    chute.set_plate_velocity(V)
    mass = chute.mass

    steps_per_sample = max(1, int(round(p["sample_travel"] / (V * dt))))
    sample_travel = steps_per_sample * V * dt
    samples_per_window = max(2, int(round(p["window_travel"] / sample_travel)))
    window_travel = samples_per_window * sample_travel
    record_from = max(0.0, p["min_travel"] - window_travel)
    total_samples = int(math.ceil(max_travel / sample_travel))
    # Expected length if steady at min_travel (for the progress ETA).
    expected = p["min_travel"] + (p["measure_windows"] + 1) * window_travel

    rec = {k: [] for k in ("sample", "grain", "x", "y", "dx", "dy", "vx", "vy", "omega")}
    con = {k: [] for k in ("sample", "a", "b", "fx", "fy", "ax", "ay", "lx", "ly", "overlap")}
    diag = {k: [] for k in ("travel", "time", "plate_x", "lid_x", "ke_mean", "overlap_max",
                            "overlap_mean", "n_contacts", "flux")}
    win = {k: [] for k in ("start", "end", "flux", "change", "steady", "pressure", "flux_all")}
    win_profiles = []
    st_prev = chute.state()
    n_recorded = 0
    steady_travel = math.nan
    n_measured = 0
    n_resets = 0
    n_jam = 0
    jammed = False
    top_prev = chute.lid_x if chute.lid is not None else float(np.min(x0 - radius))
    window_buf = []  # (y_mid, dx, mass) of the current window, for the steady test
    pressure_buf = []
    last_log = time.perf_counter()
    t_step = 0.0
    where = scene.id
    for k in range(1, total_samples + 1):
        t0 = time.perf_counter()
        chute.step(steps_per_sample)
        t_step += time.perf_counter() - t0
        travel = k * sample_travel
        st = chute.state()
        ct = chute.contacts()
        tag = f"simulate {where} (t={chute.time:.1f}, plate travel {travel:.2f} d)"
        d = dem.check_state(st, ct, chute, tag, overlap_max=p["overlap_max"],
                            ke_max=p["ke_max"], x_top=chute.lid_x)
        dxs = st["x"] - st_prev["x"]
        flux_inst = float(np.sum(mass * dxs) / (np.sum(mass) * sample_travel))
        h = chute.plate_x - st["x"]
        band = (h >= h_lo) & (h <= h_hi)
        for key, val in (("travel", travel), ("time", chute.time), ("plate_x", chute.plate_x),
                         ("lid_x", chute.lid_x if chute.lid is not None else math.nan),
                         ("ke_mean", d["ke_mean"]), ("overlap_max", d["overlap_max"]),
                         ("overlap_mean", d["overlap_mean"]), ("n_contacts", d["n_contacts"]),
                         ("flux", flux_inst)):
            diag[key].append(val)
        # Band statistics for the steady-state test (mass-weighted flux, eq. 1).
        idx = np.nonzero(band)[0]
        y_mid = st["y"][idx] - 0.5 * (st["y"][idx] - st_prev["y"][idx])
        window_buf.append((y_mid, dxs[idx], mass[idx]))
        a, bb = ct["a"], ct["b"]
        in_c = band[a] | ((bb >= 0) & band[np.maximum(bb, 0)])
        ax, ay = st["x"][a], st["y"][a]
        lx = np.where(bb >= 0, ax - st["x"][np.maximum(bb, 0)], ax - ct["cx"])
        ly = np.where(bb >= 0, ay - st["y"][np.maximum(bb, 0)], ay - ct["cy"])
        band_area = 2 * b * (h_hi - h_lo)
        # Virial pressure (trace/2 of the contact stress) over contacts within the band.
        both = band[a] & ((bb < 0) | band[np.maximum(bb, 0)])
        pressure_buf.append(float(np.sum((ct["fx"] * lx + ct["fy"] * ly)[both]) / (2 * band_area)))
        if travel >= record_from - 1e-9:
            n_recorded += 1
            s_id = len(diag["travel"]) - 1
            rec["sample"].append(np.full(len(idx), s_id, np.int32))
            rec["grain"].append(idx.astype(np.int32))
            for key in ("x", "y", "vx", "vy", "omega"):
                rec[key].append(st[key][idx].astype(np.float32))
            rec["dx"].append(dxs[idx].astype(np.float32))
            rec["dy"].append((st["y"] - st_prev["y"])[idx].astype(np.float32))
            sel = np.nonzero(in_c)[0]
            con["sample"].append(np.full(len(sel), s_id, np.int32))
            con["a"].append(a[sel])
            con["b"].append(bb[sel])
            for key, arr in (("fx", ct["fx"]), ("fy", ct["fy"]), ("ax", ax), ("ay", ay),
                             ("lx", lx), ("ly", ly), ("overlap", ct["overlap"])):
                con[key].append(arr[sel].astype(np.float32))
        st_prev = st

        if k % samples_per_window == 0:
            yy = np.concatenate([w[0] for w in window_buf])
            dd = np.concatenate([w[1] for w in window_buf])
            mm = np.concatenate([w[2] for w in window_buf])
            flux = float(np.sum(mm * dd) / (np.sum(mm) * sample_travel))
            prof = window_profile(yy, dd, sample_travel, b, p["steady_bin_width"])
            change = (float(np.nanmean(np.abs(prof - win_profiles[-1])))
                      if win_profiles else math.inf)
            # Flux over this and the previous window: single windows scatter by a few
            # percent from intermittent slips of the whole column.
            flux2 = 0.5 * (flux + win["flux"][-1]) if win["flux"] else flux
            # An arched (jammed) column stands still while the plate recedes, and grains
            # resting on the plate then look like a steady plug: watch the column top (lid
            # or free surface).  Under a lid, steady state also needs the whole column to
            # follow the plate (incompressible); a free-surface column may still be dilating.
            flux_all = float(np.mean(diag["flux"][-samples_per_window:]))
            top_now = chute.lid_x if chute.lid is not None else float(np.min(st["x"] - radius))
            top_speed = (top_now - top_prev) / window_travel
            top_prev = top_now
            column_follows = (abs(flux_all - 1.0) <= p["steady_loss_tol"]
                              if chute.lid is not None else True)
            n_jam = n_jam + 1 if (travel >= p["min_travel"] and top_speed < 0.1) else 0
            steady_now = (travel - window_travel >= p["min_travel"] - 1e-9
                          and abs(flux2 - 1.0) <= p["steady_flux_tol"]
                          and change <= p["steady_profile_tol"] and column_follows)
            if not math.isnan(steady_travel) and (abs(flux - 1.0) > p["steady_loss_tol"]
                                                  or not column_follows):
                # Steady state lost (e.g. the column jammed): the windows measured so far
                # no longer count, and steady state must be shown again from here.
                for j in range(len(win["steady"]) - n_measured, len(win["steady"])):
                    win["steady"][j] = 0
                print(f"[simulate {where}] steady state lost at travel {travel:.1f} d "
                      f"(window flux {flux:.3f}); measuring again", file=log, flush=True)
                steady_travel, n_measured = math.nan, 0
                n_resets += 1
                steady_now = False
            if math.isnan(steady_travel) and steady_now:
                steady_travel = travel - window_travel  # this window is the first steady one
            measuring = not math.isnan(steady_travel)
            n_measured += int(measuring)
            win["start"].append(travel - window_travel)
            win["end"].append(travel)
            win["flux"].append(flux)
            win["change"].append(change)
            win["steady"].append(int(measuring))
            win["pressure"].append(float(np.mean(pressure_buf)))
            win["flux_all"].append(flux_all)
            win_profiles.append(prof)
            window_buf, pressure_buf = [], []
            if travel >= p["min_travel"] and flux < p["no_flow_flux"]:
                raise dem.DEMError(
                    f"{tag}: no flow — the measured section moves at {flux:.2f} of the plate "
                    f"speed (guard no_flow_flux = {p['no_flow_flux']}); the tilt "
                    f"{scene.tilt_deg:g} deg may be beyond the flow limit 90 deg - wall "
                    "friction angle, or the material has arched")
            if n_measured >= p["measure_windows"]:
                break
            if n_jam >= 3:
                jammed = True
                print(f"[simulate {where}] JAMMED: for 3 windows the column top has stood "
                      f"still while the plate receded (top speed {top_speed:.3f}, whole-column "
                      f"flux {flux_all:.3f}: arching between the walls); stopping, the run is "
                      "flagged unsteady", file=log, flush=True)
                break
        now = time.perf_counter()
        if now - last_log >= p["progress_seconds"] or k == 1:
            rate = k * steps_per_sample / max(t_step, 1e-9)
            goal = expected if math.isnan(steady_travel) else (
                steady_travel + p["measure_windows"] * window_travel)
            left_steps = max(0.0, goal - travel) / (V * dt)
            print(f"[simulate {where}] travel {travel:6.2f}/{goal:.1f} d "
                  f"({100 * travel / goal:5.1f}%), flux {flux_inst:5.3f}, "
                  f"steady {'yes @%.1f d' % steady_travel if not math.isnan(steady_travel) else 'no'}, "
                  f"{rate:,.0f} steps/s ({rate * chute.n:,.0f} grain-steps/s), "
                  f"~{left_steps / rate:,.0f} s left", file=log, flush=True)
            last_log = now
    wall = time.perf_counter() - t_wall0
    steady = not math.isnan(steady_travel) and not jammed
    steps = k * steps_per_sample
    print(f"[simulate {where}] done: travel {travel:.2f} d, steady "
          f"{'from %.1f d' % steady_travel if steady else 'NOT reached'}, {steps} steps in "
          f"{wall:.1f} s ({steps / t_step:,.0f} steps/s stepping)", file=log, flush=True)

    cat = {key: (np.concatenate(v) if v else np.zeros(0)) for key, v in rec.items()}
    ccat = {key: (np.concatenate(v) if v else np.zeros(0)) for key, v in con.items()}
    win_prof = np.array(win_profiles)
    # Inertial number I = gamma_dot d / sqrt(P / rho_s) from the measured windows.
    meas = np.array(win["steady"], bool)
    if meas.any():
        u_mean = np.nanmean(win_prof[meas], axis=0)
        grad = np.nanmax(np.abs(np.diff(u_mean))) / p["steady_bin_width"] * V
        pressure = float(np.mean(np.array(win["pressure"])[meas]))
        inertial = float(grad / math.sqrt(max(pressure, 1e-12)))
    else:
        pressure, inertial = math.nan, math.nan
    n_diag = len(diag["travel"])
    ds = xr.Dataset(
        {
            "radius": var(radius, ("grain",), "d", "grain radius"),
            "mass": var(mass, ("grain",), "rho_s d^2", "grain mass (2D, grain density 1)"),
            "sample_travel": var(np.array(diag["travel"]), ("sample",), "d",
                                 "plate travel at the sample"),
            "sample_time": var(np.array(diag["time"]), ("sample",), "sqrt(d/g)", "time"),
            "plate_x": var(np.array(diag["plate_x"]), ("sample",), "d", "plate position"),
            "lid_x": var(np.array(diag["lid_x"]), ("sample",), "d", "lid position (NaN: no lid)"),
            "ke_mean": var(np.array(diag["ke_mean"]), ("sample",), "rho_s g d^3",
                           "mean kinetic energy per grain"),
            "overlap_max": var(np.array(diag["overlap_max"]), ("sample",), "1",
                               "largest contact overlap over grain diameter"),
            "overlap_mean": var(np.array(diag["overlap_mean"]), ("sample",), "1",
                                "mean contact overlap over grain diameter"),
            "n_contacts": var(np.array(diag["n_contacts"]), ("sample",), "1", "number of contacts"),
            "flux_all": var(np.array(diag["flux"]), ("sample",), "1",
                            "mass-weighted mean relative displacement of all grains over the "
                            "sample interval"),
            "record_sample": var(cat["sample"].astype(np.int32), ("record",), "1",
                                 "sample index of the grain record"),
            "record_grain": var(cat["grain"].astype(np.int32), ("record",), "1", "grain index"),
            "x": var(cat["x"], ("record",), "d", "grain centre along the channel"),
            "y": var(cat["y"], ("record",), "d", "grain centre across the channel"),
            "dx": var(cat["dx"], ("record",), "d", "displacement along x since the previous sample"),
            "dy": var(cat["dy"], ("record",), "d", "displacement along y since the previous sample"),
            "vx": var(cat["vx"], ("record",), "sqrt(g d)", "grain velocity along x"),
            "vy": var(cat["vy"], ("record",), "sqrt(g d)", "grain velocity along y"),
            "omega": var(cat["omega"], ("record",), "sqrt(g/d)", "grain angular velocity"),
            "contact_sample": var(ccat["sample"].astype(np.int32), ("contact",), "1",
                                  "sample index of the contact"),
            "contact_a": var(ccat["a"].astype(np.int32), ("contact",), "1", "grain index of body a"),
            "contact_b": var(ccat["b"].astype(np.int32), ("contact",), "1",
                             "grain index of body b, or -1 wall, -2 plate, -3 lid"),
            "fx": var(ccat["fx"], ("contact",), "rho_s g d^2", "contact force on a from b, x"),
            "fy": var(ccat["fy"], ("contact",), "rho_s g d^2", "contact force on a from b, y"),
            "ax": var(ccat["ax"], ("contact",), "d", "centre of grain a, x"),
            "ay": var(ccat["ay"], ("contact",), "d", "centre of grain a, y"),
            "lx": var(ccat["lx"], ("contact",), "d",
                      "branch vector x: centre a minus centre b (or minus contact point)"),
            "ly": var(ccat["ly"], ("contact",), "d",
                      "branch vector y: centre a minus centre b (or minus contact point)"),
            "overlap": var(ccat["overlap"], ("contact",), "d", "contact overlap"),
            "window_start": var(np.array(win["start"]), ("window",), "d",
                                "plate travel at window start"),
            "window_end": var(np.array(win["end"]), ("window",), "d", "plate travel at window end"),
            "window_flux": var(np.array(win["flux"]), ("window",), "1",
                               "flux condition eq. 1: mass-weighted mean u in the measured band"),
            "window_change": var(np.array(win["change"]), ("window",), "1",
                                 "mean |u_k(y) - u_{k-1}(y)| against the previous window"),
            "window_steady": var(np.array(win["steady"], np.int8), ("window",), "flag",
                                 "1: window measured in steady state (from steady onset on)"),
            "window_flux_all": var(np.array(win["flux_all"]), ("window",), "1",
                                   "mean relative velocity of the whole column (1: it follows "
                                   "the plate; well below 1: jammed)"),
            "window_pressure": var(np.array(win["pressure"]), ("window",), "rho_s g d",
                                   "virial contact pressure in the measured band"),
        },
        coords={
            "grain": var(np.arange(len(radius)), ("grain",), "1", "grain index"),
            "sample": var(np.arange(n_diag), ("sample",), "1", "sample index"),
            "window": var(np.arange(len(win["start"])), ("window",), "1", "window index"),
        },
        attrs={
            "title": f"chuteflow DEM run {scene.id}",
            "width": scene.width, "half_width": b, "tilt_deg": scene.tilt_deg,
            "seed": scene.seed, "variant": scene.variant, "column": scene.column,
            "n_grains": chute.n, "plate_speed": V, "dt": dt,
            "steps_per_sample": steps_per_sample, "sample_interval_travel": sample_travel,
            "window_travel": window_travel, "band_h_lo": h_lo, "band_h_hi": h_hi,
            "column_height": column_h, "area_fraction_packed": area_fraction,
            "lid_force": f_lid, "steady": int(steady), "steady_travel": steady_travel,
            "n_steady_resets": n_resets, "jammed": int(jammed),
            "total_travel": travel, "n_windows_measured": int(meas.sum()),
            "inertial_number": inertial, "band_pressure_sim_units": pressure,
            "steps": steps, "stepping_seconds": t_step,
            "steps_per_second": steps / t_step,
            "grain_steps_per_second": steps * chute.n / t_step,
            "overhead_fraction": (wall - t_step) / wall,
            "grain_density_g_cm3": GRAIN_DENSITY_G_CM3, "grain_diameter_mm": GRAIN_DIAMETER_MM,
        },
    )
    return ds


def run(scene_id: str, packing_path: str, cfg: dict, out_path: str, log=sys.stderr) -> None:
    """I/O edge of the simulate stage."""
    t0 = time.perf_counter()
    scene = Scene.parse(scene_id)
    packing = open_dataset(packing_path, stage="pack", require=("radius", "x", "y"))
    ds = run_scene(scene, packing, cfg["physics"], cfg["simulate"], log)
    ds.attrs.update(provenance("simulate", cfg, time.perf_counter() - t0,
                               scene=scene.as_dict(), packing=str(packing_path)))
    write_dataset(ds, out_path)
