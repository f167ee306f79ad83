"""Two scenes' fits and profiles side by side for a study's table (a free column against the
lid scene, one engine against another): each quantity with its reported error, the band's
sigma_x with a seed-level error, and z; a few-seed side borrows the seed-level spread of a
reference profile (`sd_prof`)."""
from __future__ import annotations

import math

import numpy as np

QUANTITIES = (("beta", "d"), ("delta_10", "d"), ("u_wall", ""), ("u_inf", ""),
              ("momentum_balance", ""))


def band_sigma_x_windows(prof) -> np.ndarray:
    h = prof["h"].values
    inband = (h >= prof.attrs["band_h_lo"]) & (h <= prof.attrs["band_h_hi"])
    return prof["col_sigma_x_window"].values[:, inband].mean(axis=1)


def seed_means(prof, per_window) -> np.ndarray:
    seed = prof["seed"].values
    return np.array([per_window[seed == s].mean() for s in np.unique(seed)])


def seed_level(prof, per_window, ref_sd: float) -> tuple[float, float]:
    """Mean over seeds and its error: the seeds' own scatter from 3 seeds on, else the
    reference campaign's between-seed sd `ref_sd` over sqrt(n seeds)."""
    m = seed_means(prof, per_window)
    sd = float(np.std(m, ddof=1)) if len(m) >= 3 else ref_sd
    return float(np.mean(m)), sd / math.sqrt(len(m))


def compare(full_fit, lid_fit, full_prof, lid_prof, sd_prof=None) -> tuple[str, bool, bool]:
    """The table, whether the kinematics and the balance agree within 2 sigma, and whether the
    band's stresses (the walls' share of its weight, sigma_x in it) do.  Their between-seed
    sd comes from `sd_prof` (a campaign's profile), else from lid_prof's seeds: a reference
    of 2 seeds must name a campaign, since the sd of two means is no estimate."""
    rows = ["| quantity | lid scene | free-surface column | z |", "|---|---|---|---|"]
    equal = True
    stresses_equal = True
    def value(f, q):
        if q == "u_wall":
            return 0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"]))
        return float(f[q])

    for q, _ in QUANTITIES:
        a, ea = value(lid_fit, q), float(lid_fit[q + "_err"])
        b, eb = value(full_fit, q), float(full_fit[q + "_err"])
        z = (b - a) / math.hypot(ea, eb)
        equal &= abs(z) <= 2
        rows.append(f"| {q} | {a:.3f} ± {ea:.3f} | {b:.3f} ± {eb:.3f} | {z:+.2f} |")
    stresses = (("walls carry (of band weight)", lambda p: -p["budget_wall_window"].values,
                 ".3f", ""),
                ("σ_x in the band (ρgd)", band_sigma_x_windows, ".2f", " ({pct:+.1f}%)"))
    for name, per_window, fmt, extra in stresses:
        sd_of = lid_prof if sd_prof is None else sd_prof
        ref_sd = float(np.std(seed_means(sd_of, per_window(sd_of)), ddof=1))
        a, ea = seed_level(lid_prof, per_window(lid_prof), ref_sd)
        b, eb = seed_level(full_prof, per_window(full_prof), ref_sd)
        z = (b - a) / math.hypot(ea, eb)
        stresses_equal &= abs(z) <= 2
        rows.append(f"| {name} | {a:{fmt}} ± {ea:{fmt}} | {b:{fmt}} ± {eb:{fmt}} | {z:+.2f}"
                    f"{extra.format(pct=100 * (b / a - 1))} |")
    return "\n".join(rows) + "\n", equal, stresses_equal
