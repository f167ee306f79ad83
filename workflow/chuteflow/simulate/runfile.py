"""The run-file contract: every variable of a run file (RUN_VARIABLES, COLUMN_VARIABLES), its
attributes, and the dataset built from a finished run."""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..core.io import var
from . import column

GRAIN_DENSITY_G_CM3 = 2.7   # aluminium rods (paper section II), for re-dimensionalising



GRAIN_DIAMETER_MM = 2.5



def _run_attrs(scene, setup, servo, sched, monitor, win, win_profiles, p, chute, t) -> dict:
    """The run's global attributes: scene, numerics, steady-state outcome, lid, cost
    (`setup`: the driver's Setup)."""
    b, V = scene.half_width, setup.V
    inertial, pressure = _inertial_number(win, win_profiles, p["steady_bin_width"], V)
    f_lid = servo.force if servo is not None else setup.f_lid
    travel, steps, t_step, wall = t["travel"], t["steps"], t["t_step"], t["wall"]
    return {
        "title": f"chuteflow DEM run {scene.id}",
        "width": scene.width, "half_width": b, "tilt_deg": scene.tilt_deg,
        "seed": scene.seed, "variant": scene.variant, "column": scene.column,
        "engine": getattr(chute, "engine", "pymunk"),
        "n_grains": chute.n, "plate_speed": V, "dt": chute.numerics.dt,
        "steps_per_sample": sched.steps_per_sample,
        "sample_interval_travel": sched.sample_travel,
        "window_travel": sched.window_travel, "band_h_lo": setup.h_lo,
        "band_h_hi": setup.h_hi,
        "column_height": setup.column_h, "area_fraction_packed": setup.area_fraction,
        "lid_force": f_lid, "lid_force_initial": setup.f_lid,
        "lid_servo_gain": servo.gain if servo is not None else 0.0,
        "lid_k_mu_eff": (p["janssen_k_mu"] * setup.f_lid / f_lid if f_lid > 0 else math.nan),
        "gravity_scale": setup.g_scale,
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
    """The column fields and the band budget (chuteflow.simulate.column) of every window."""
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
