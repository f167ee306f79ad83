"""The period's length (issue 38, item 1; studies/periodic/README.md, "The period"): the
along-flow correlation of the velocity and shear-stress fluctuations in the periodic
column, from the pipeline's run files at 2b = 16 with L = 64 d (length.yaml) beside the
default L = 20, and the widths at both lengths.

    python studies/periodic/length.py correlate RUN.nc ... --out studies/periodic/length/correlation.nc
    python studies/periodic/length.py report    # length.md, figures/length.png

`correlate` reads raw run files (not committed) and writes the small correlation file;
`report` reads it and the committed fits (studies/periodic/length/fits, pipeline/fits).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import xarray as xr
from chuteflow.lab import open_dataset, provenance, write_dataset

HERE = Path(__file__).parent
OUT = HERE / "length"
ZONE_WALL = 4.0     # d from a wall: the sheared layers
DX_BIN = 0.5        # d: the separation bins of the correlation


def grain_moments(run: xr.Dataset, s: int, n: int) -> np.ndarray:
    """Each grain's share of the contact shear moment sum 0.5 (f_x l_y + f_y l_x) in sample
    s (a grain-grain contact split evenly between its two grains; a wall contact all to
    its grain): the per-grain shear stress times its area, up to a constant."""
    m = run["contact_sample"].values == s
    a, b = run["contact_a"].values[m], run["contact_b"].values[m]
    mom = 0.5 * (run["fx"].values[m] * run["ly"].values[m]
                 + run["fy"].values[m] * run["lx"].values[m])
    out = np.zeros(n)
    grain = b >= 0
    np.add.at(out, a, np.where(grain, 0.5 * mom, mom))
    np.add.at(out, b[grain], 0.5 * mom[grain])
    return out


def pair_correlation(x, y, q, length, row, dx_edges):
    """sum over pairs in one row band (|y_i - y_j| < 0.5, both selected by `row`) of
    q_i q_j by their separation along x (minimum image over the period), and pair counts."""
    xs, ys, qs = x[row], y[row], q[row]
    dx = np.abs(xs[:, None] - xs[None, :]) % length
    dx = np.minimum(dx, length - dx)
    near = (np.abs(ys[:, None] - ys[None, :]) < 0.5) & ~np.eye(len(xs), dtype=bool)
    k = np.digitize(dx, dx_edges) - 1
    ok = near & (k >= 0) & (k < len(dx_edges) - 1)
    prod = (qs[:, None] * qs[None, :])[ok]
    return (np.bincount(k[ok], weights=prod, minlength=len(dx_edges) - 1),
            np.bincount(k[ok], minlength=len(dx_edges) - 1))


def row_means(y: np.ndarray, q: np.ndarray, y_edges: np.ndarray) -> tuple:
    """Each grain's row (1 d across the flow) mean of q in the same sample, and the number of
    grains in its row."""
    k = np.clip(np.digitize(y, y_edges) - 1, 0, len(y_edges) - 2)
    nb = len(y_edges) - 1
    cnt = np.bincount(k, minlength=nb)
    return (np.bincount(k, weights=q, minlength=nb) / np.maximum(cnt, 1))[k], cnt[k]


def correlate_run(path: Path) -> xr.Dataset:
    """One run's normalised along-flow correlations R(dx) of the velocity (dx per sample
    over the plate's travel) and of the per-grain shear moment, each about the run's
    time-mean profile (1 d bins), in the walls' layers and in the core; and the share of each
    field's fluctuation in its row's mean (a row moving as a whole), beside the 1/N_row that
    independent grains would give. (Fluctuations about the row mean of the same sample would
    sum to zero along each row and bias R by about -1/N_row, a bias that moves with L.)"""
    run = open_dataset(path)
    L = float(run.attrs["periodic_length"])
    b = float(run.attrs["half_width"])
    travel = run["sample_travel"].values
    ds_travel = np.diff(np.concatenate([[0.0], travel]))
    start = float(run["window_start"].values[1])      # window 0 is the settling
    samples = [s for s in range(len(travel)) if travel[s] > start + 1e-9]
    rs, rg = run["record_sample"].values, run["record_grain"].values
    n = run.sizes["grain"]
    y_edges = np.linspace(-b, b, int(round(2 * b)) + 1)
    # the run's mean profiles of both fields, 1 d bins
    per = []
    for s in samples:
        m = rs == s
        g, yy = rg[m], run["y"].values[m]
        u = run["dx"].values[m] / ds_travel[s]
        mom = grain_moments(run, s, n)[g]
        per.append((run["x"].values[m] % L, yy, u, mom))
    dx_edges = np.arange(0.0, 0.5 * L + 1e-9, DX_BIN)
    zones = {"wall": lambda yy: b - np.abs(yy) < ZONE_WALL,
             "core": lambda yy: np.abs(yy) < 0.5 * b}
    k_all = np.clip(np.digitize(np.concatenate([p[1] for p in per]), y_edges) - 1, 0,
                    len(y_edges) - 2)
    out = {}
    for j, name in ((2, "u"), (3, "s")):
        v = np.concatenate([p[j] for p in per])
        nb = len(y_edges) - 1
        profile = np.bincount(k_all, weights=v, minlength=nb) / np.maximum(
            np.bincount(k_all, minlength=nb), 1)
        for zone, sel in zones.items():
            acc, cnt, var, var_row, nvar, inv_n = 0.0, 0.0, 0.0, 0.0, 0, 0.0
            for x, yy, u, mom in per:
                q = u if name == "u" else mom
                k = np.clip(np.digitize(yy, y_edges) - 1, 0, nb - 1)
                dq = q - profile[k]
                rmean, n_row = row_means(yy, q, y_edges)
                row = sel(yy)
                a, c = pair_correlation(x, yy, dq, L, row, dx_edges)
                acc, cnt = acc + a, cnt + c
                var += float(np.sum(dq[row] ** 2))
                var_row += float(np.sum((rmean - profile[k])[row] ** 2))
                inv_n += float(np.sum(1.0 / n_row[row]))
                nvar += int(row.sum())
            out[f"R_{name}_{zone}"] = ("dx", (acc / np.maximum(cnt, 1)) / (var / max(nvar, 1)))
            out[f"uniform_{name}_{zone}"] = ((), var_row / var)
            out[f"uniform_noise_{name}_{zone}"] = ((), inv_n / max(nvar, 1))
    centres = 0.5 * (dx_edges[1:] + dx_edges[:-1])
    ds = xr.Dataset(out, coords={"dx": centres})
    ds = ds.expand_dims(run=[path.stem])
    ds["length"] = ("run", [L])
    ds["half_width"] = ("run", [b])
    return ds


def correlate(paths: list[Path], out: Path) -> None:
    import time

    t0 = time.perf_counter()
    parts = []
    for p in paths:
        parts.append(correlate_run(p))
        print(f"{p.name}: done ({time.perf_counter() - t0:.0f} s)", flush=True)
    dxmax = max(p.sizes["dx"] for p in parts)
    ds = xr.concat([p.reindex(dx=max(parts, key=lambda q: q.sizes["dx"])["dx"])
                    for p in parts], dim="run")
    assert ds.sizes["dx"] == dxmax
    for k in ds.data_vars:
        if k.startswith("uniform_noise_"):
            field, zone = k.split("_")[2:]
            ds[k].attrs = {"units": "1", "long_name": (
                f"the row-mean share independent grains would give (mean 1/N_row), "
                f"{'velocity' if field == 'u' else 'shear moment'}, {zone} zone")}
        elif k.startswith("uniform_"):
            field, zone = k.split("_")[1:]
            ds[k].attrs = {"units": "1", "long_name": (
                f"share of the {'velocity' if field == 'u' else 'shear-moment'} fluctuation "
                f"in its row's mean in the same sample (a row moving as a whole), {zone} zone")}
        if k.startswith("R_"):
            field, zone = k.split("_")[1:]
            ds[k].attrs = {"units": "1", "long_name": (
                f"normalised along-flow correlation of the {'velocity' if field == 'u' else 'shear-moment'} "
                f"fluctuation, pairs within 0.5 d across the flow, {zone} zone")}
    ds["dx"].attrs = {"units": "d", "long_name": "separation along the flow (minimum image)"}
    ds["run"].attrs = {"units": "1", "long_name": "the run file's name"}
    ds["length"].attrs = {"units": "d", "long_name": "the period L"}
    ds["half_width"].attrs = {"units": "d", "long_name": "half width b"}
    ds.attrs |= provenance("periodic_length_correlation",
                           {"zone_wall": ZONE_WALL, "dx_bin": DX_BIN,
                            "runs": [p.name for p in paths]}, time.perf_counter() - t0)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_dataset(ds, out)


def crossing(dx: np.ndarray, r: np.ndarray, level: float) -> float:
    """The first separation (beyond the empty nearest bins) at which r falls to `level`,
    linearly interpolated; NaN if it never does."""
    ok = np.isfinite(r) & (dx > 0.6)
    x, v = dx[ok], r[ok]
    below = np.nonzero(v <= level)[0]
    if not len(below):
        return float("nan")
    i = below[0]
    if i == 0:
        return float(x[0])
    return float(x[i - 1] + (level - v[i - 1]) * (x[i] - x[i - 1]) / (v[i] - v[i - 1]))


def fit_values(path: Path) -> dict:
    f = open_dataset(path)
    return {k: (float(f[k]), float(f[f"{k}_err"])) for k in ("beta", "delta_10", "u_inf")} | {
        "u_wall": (0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"])),
                   float(f["u_wall_err"])),
        "seeds": int(f.attrs["n_seeds"])}


def report(corr: Path = OUT / "correlation.nc") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = open_dataset(corr)
    lengths = sorted(set(ds["length"].values.tolist()))
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    rows = []
    for ax, field, title in ((axes[0], "u", "velocity"), (axes[1], "s", "shear moment")):
        for L, colour in zip(lengths, ("tab:blue", "tab:red", "tab:green")):
            sel = ds.where(ds["length"] == L, drop=True)
            for zone, style in (("wall", "-"), ("core", "--")):
                r = sel[f"R_{field}_{zone}"].mean("run").values
                dx = sel["dx"].values
                ok = np.isfinite(r) & (dx > 0.6)
                ax.plot(dx[ok], r[ok], style, color=colour,
                        label=f"L = {L:g} d, {zone} ({sel.sizes['run']} runs)")
                at = {s: float(np.interp(s, dx[ok], r[ok])) for s in (2.0, 5.0, 9.75)}
                rows.append((title, L, zone, sel.sizes["run"], crossing(dx, r, np.exp(-1)),
                             at, float(sel[f"uniform_{field}_{zone}"].mean()),
                             float(sel[f"uniform_noise_{field}_{zone}"].mean())))
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_xlabel("separation along the flow Δx / d")
        ax.set_title(f"{title} fluctuation, 2b = 16")
    axes[0].set_ylabel("R(Δx)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    (HERE / "figures").mkdir(exist_ok=True)
    fig.savefig(HERE / "figures" / "length.png", dpi=150)
    lines = ["# The period's length", "",
             ("Generated by `python studies/periodic/length.py report` from "
              "`studies/periodic/length/correlation.nc` (made by `length.py correlate` from the "
              "pipeline's run files of `config/periodic.yaml` at 2b = 16, L = 20, and "
              "`studies/periodic/length.yaml`, L = 64) and the fits in "
              "`studies/periodic/pipeline/fits/` (L = 20) and `studies/periodic/length/fits/` "
              "(L = 64). R(Δx): the normalised correlation of a field's fluctuation about the "
              "run's time-mean profile between grains Δx apart along the flow (minimum image) "
              "and within 0.5 d across it; 'wall': within "
              f"{ZONE_WALL:g} d of a wall, 'core': |y| < b/2. If the period cut the flow's "
              "structure, R at L = 20 would differ from R at L = 64 over the separations both "
              "hold (Δx ≤ 10 d). 'Row share': the part of the fluctuation's variance in its "
              "row's mean in the same sample (a row moving as a whole), beside the 1/N_row that "
              "independent grains would give."), "",
             ("| field | L (d) | zone | runs | R = 1/e at Δx (d) | R(2 d) | R(5 d) | R(9.75 d) "
              "| row share | 1/N_row |"), "|---|---|---|---|---|---|---|---|---|---|"]
    for title, L, zone, n, le, at, un, noise in rows:
        lines.append(f"| {title} | {L:g} | {zone} | {n} | {le:.2f} | {at[2.0]:.3f} | "
                     f"{at[5.0]:.3f} | {at[9.75]:.3f} | {un:.3f} | {noise:.3f} |")
    fits = [("L = 20 (pipeline, `config/periodic.yaml`)",
             HERE / "pipeline" / "fits" / "w16_t0_periodic_free.nc"),
            ("L = 64 (`length.yaml`)", OUT / "fits" / "w16_t0_periodic_free.nc")]
    have = [(n, fit_values(f)) for n, f in fits if f.exists()]
    if have:
        lines += ["", "The widths at both lengths (the fit stage's reported values):", "",
                  "| period | seeds | β (d) | δ₁₀ (d) | u_wall | U∞ |", "|---|---|---|---|---|---|"]
        for n, v in have:
            lines.append(f"| {n} | {v['seeds']} | " + " | ".join(
                f"{v[k][0]:.2f} ± {v[k][1]:.2f}" for k in ("beta", "delta_10", "u_wall",
                                                           "u_inf")) + " |")
        if len(have) == 2:
            z = {k: (have[1][1][k][0] - have[0][1][k][0]) / np.hypot(have[1][1][k][1],
                                                                      have[0][1][k][1])
                 for k in ("beta", "delta_10", "u_wall", "u_inf")}
            lines += ["", "L = 64 against L = 20, z: " + ", ".join(
                f"{k} {v:+.2f}" for k, v in z.items()) + "."]
    (HERE / "length.md").write_text("\n".join(lines) + "\n")
    print((HERE / "length.md").read_text())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("correlate")
    c.add_argument("runs", nargs="+", type=Path)
    c.add_argument("--out", type=Path, default=OUT / "correlation.nc")
    sub.add_parser("report")
    a = ap.parse_args(argv)
    if a.cmd == "correlate":
        correlate(a.runs, a.out)
        print(open_dataset(a.out))
    else:
        report()
    return 0


if __name__ == "__main__":
    sys.exit(main())
