"""The README's result tables, generated from result files (never typed in by hand).

`python -m chuteflow widths-table DIR` prints the beta(2b) table of a folder holding
fits/beta_vs_width.nc (a reproduction's results/ or a committed study such as
studies/widths/); tests/test_readme.py checks that the README shows exactly this output.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .io import open_dataset


def _pm(v: float, e: float, fmt: str = ".2f", scale: float = 1.0) -> str:
    if not np.isfinite(v):
        return "—"
    efmt = fmt.lstrip("+")
    return f"{v * scale:{fmt}} ± {e * scale:{efmt}}" if np.isfinite(e) else f"{v * scale:{fmt}}"


def widths_table(folder: str | Path) -> str:
    """beta, delta_10, wall slip, plug velocity, momentum balance and the band budget per
    width, each ± its reported standard error (the largest of bootstrap, between-seed and
    seed-variance-model errors), with the seeds x windows behind it."""
    d = open_dataset(Path(folder) / "fits" / "beta_vs_width.nc", stage="fit",
                     require=("beta", "beta_err"))
    rows = [("| 2b (d) | seeds × windows | β (d) | δ₁₀ (d) | wall slip u_wall | plug U∞ | "
             "momentum balance (%) | walls carry (of the band's weight) | "
             "σ_x lower/upper cut − 1 (%) | χ²/dof vs noise |"),
            "|---|---|---|---|---|---|---|---|---|---|"]
    for i, w in enumerate(d["width"].values):
        def g(k, i=i):
            return float(d[k].values[i]) if k in d else math.nan

        def g_err(q, i=i):   # the reported error; the profile's where a file has none
            e = g(q + "_err", i)
            return e if math.isfinite(e) else g(q + "_se", i)
        n, m = int(d["n_seeds"].values[i]), int(d["n_windows"].values[i])
        rows.append(
            f"| {w:g} | {n} × {m / max(n, 1):.0f} | {_pm(g('beta'), g('beta_err'))} | "
            f"{_pm(g('delta_10'), g('delta_10_err'))} | {_pm(g('u_wall'), g('u_wall_err'), '.3f')} | "
            f"{_pm(g('u_inf'), g('u_inf_err'), '.3f')} | "
            f"{_pm(g('momentum_balance'), g('momentum_balance_err'), '+.1f', 100.0)} | "
            f"{_pm(-g('budget_wall'), g_err('budget_wall'), '.3f')} | "
            f"{_pm(g('band_sigma_x_change'), g('band_sigma_x_change_se'), '+.1f', 100.0)} | "
            f"{g('chi2_per_dof_noise'):.1f} |")
    return "\n".join(rows) + "\n"


def readme_block(text: str, name: str) -> str | None:
    """The text between <!-- BEGIN name --> and <!-- END name --> (None if absent)."""
    start, end = f"<!-- BEGIN {name} -->\n", f"<!-- END {name} -->"
    if start not in text or end not in text:
        return None
    return text.split(start, 1)[1].split(end, 1)[0]
