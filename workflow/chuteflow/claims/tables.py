"""The report's two tables: the shear-zone widths of every scene (from the fit files) and
every DEM run's steady-state and overlap diagnostics (from the run files' attributes), as
rows of plain values a CSV or a reader's eye takes directly."""
from __future__ import annotations

import math

WIDTH_QUANTITIES = (("beta", "β (d)"), ("delta_10", "δ₁₀ (d)"), ("delta_e", "δₑ (d)"),
                    ("u_wall", "u_wall (V)"), ("u_inf", "U∞ (V)"))


def _pm(value: float, err: float, digits: int = 2) -> str:
    if not math.isfinite(value):
        return ""
    return f"{value:.{digits}f} ± {err:.{digits}f}" if math.isfinite(err) else f"{value:.{digits}f}"


def width_row(fit) -> dict:
    """One scene's row: its geometry, seeds, each width and velocity with its reported error
    (the `_err` that covers another realisation) and the flags a reader must see."""
    a = fit.attrs
    u_wall = 0.5 * (float(fit["u_wall_lower"]) + float(fit["u_wall_upper"]))
    values = {"beta": float(fit["beta"]), "delta_10": float(fit["delta_10"]),
              "delta_e": float(fit["delta_e"]) if "delta_e" in fit else math.nan,
              "u_wall": u_wall, "u_inf": float(fit["u_inf"])}
    row = {"scene": f"w{float(a['width']):g}_t{float(a['tilt_deg']):g}_{a['column']}_{a['variant']}",
           "2b (d)": f"{float(a['width']):g}", "tilt (deg)": f"{float(a['tilt_deg']):g}",
           "column": a["column"], "rotation": a["variant"], "seeds": int(a["n_seeds"])}
    for key, head in WIDTH_QUANTITIES:
        err = float(fit[f"{key}_err"]) if f"{key}_err" in fit else math.nan
        row[head] = _pm(values[key], err, 2 if key in ("beta", "delta_10", "delta_e") else 3)
    flags = []
    if "profile_steady" in fit and not int(fit["profile_steady"]):
        flags.append("unsteady profile")
    if "merged" in fit and int(fit["merged"]):
        flags.append("wall layers merged")
    if "at_bound" in fit and int(fit["at_bound"]):
        flags.append("fit on a bound")
    row["flags"] = "; ".join(flags) or "none"
    return row


def run_row(attrs: dict, overlap_max: float, overlap_mean: float) -> dict:
    """One DEM run's row: scene, engine, size, the steady-state verdict and its onset, the
    measured windows, the largest and mean contact overlap (% of a grain diameter), the
    inertial number, and what the run cost."""
    if int(attrs.get("jammed", 0)):
        state = "jammed"
    elif int(attrs.get("steady", 0)):
        state = "steady"
    else:
        state = "never steady"
    row = {"run": attrs["title"].split()[-1], "engine": attrs.get("engine", "pymunk"),
           "grains": int(attrs["n_grains"]), "state": state,
           "steady from (d)": f"{float(attrs['steady_travel']):.1f}",
           "windows measured": int(attrs["n_windows_measured"]),
           "travel (d)": f"{float(attrs['total_travel']):.1f}",
           "largest overlap (% d)": f"{100 * overlap_max:.2f}",
           "mean overlap (% d)": f"{100 * overlap_mean:.3f}",
           "inertial number": f"{float(attrs['inertial_number']):.1e}",
           "stepping (s)": f"{float(attrs['stepping_seconds']):.0f}"}
    if "control_drag_over_weight" in attrs:      # a periodic column's controls
        row["walls carry (of the weight)"] = f"{float(attrs['control_drag_over_weight']):.3f}"
    return row
