"""A run's grains for OVITO, ParaView or ASE: `python -m chuteflow export RUN --out DIR`.

RUN is a run file (results/runs/<scene>.nc) or a scene id (looked up below --results).  The
run file keeps the measured band's grains at every sample (positions, velocities, spin; the
grains' radii), so that is what is exported: one extended-XYZ frame per chosen sample
(`--every N`, or the last sample alone by default), written as <scene>.extxyz.  Positions
are in d with z = 0 (the scene is 2D), velocities in sqrt(g d), and `u`, the grain's
displacement along the flow since the previous sample over the plate's (dx/dX, the velocity
the profiles average: instantaneous velocities of rattlers reach many V).  `--picture FILE.png` draws the last exported frame,
grains coloured by u.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.io import ResultFileError, atomic_path, open_dataset

REQUIRED = ("radius", "record_sample", "record_grain", "x", "y", "dx", "vx", "vy", "omega",
            "sample_travel", "sample_time")


def run_path(run: str, results: str = "results") -> Path:
    """The run file of `run`: a path, or a scene id below `results`/runs/."""
    p = Path(run)
    if p.suffix == ".nc":
        if not p.exists():
            raise ResultFileError(f"export: no such run file: {p}")
        return p
    cand = Path(results) / "runs" / f"{run}.nc"
    if not cand.exists():
        raise ResultFileError(f"export: {run!r} is neither a run file nor a scene with a run "
                              f"file below {results}/runs/ (looked for {cand})")
    return cand


def frames(ds, every: int | None = None) -> list[int]:
    """The sample indices to export: every `every`-th sample that has records (the last
    always included), or the last sample alone."""
    have = np.unique(ds["record_sample"].values)
    if not len(have):
        raise ResultFileError("export: the run file holds no grain records")
    if not every:
        return [int(have[-1])]
    if every < 1:
        raise ValueError(f"export: --every must be a positive number of samples, got {every}")
    chosen = list(have[::every])
    if chosen[-1] != have[-1]:
        chosen.append(have[-1])
    return [int(s) for s in chosen]


def frame_arrays(ds, sample: int) -> dict[str, np.ndarray]:
    """The band's grains at one sample."""
    sel = ds["record_sample"].values == sample
    grain = ds["record_grain"].values[sel]
    travel = ds["sample_travel"].values
    step = travel[sample] - (travel[sample - 1] if sample > 0 else 0.0)
    return {"grain": grain, "radius": ds["radius"].values[grain],
            "x": ds["x"].values[sel], "y": ds["y"].values[sel], "vx": ds["vx"].values[sel],
            "vy": ds["vy"].values[sel], "omega": ds["omega"].values[sel],
            "u": ds["dx"].values[sel] / step}


def extxyz_frame(f: dict, ds, sample: int) -> str:
    """One frame of extended XYZ (the ASE/OVITO dialect): a box around the band, no
    periodic direction."""
    b = float(ds.attrs["half_width"])
    x0, x1 = float(f["x"].min() - 1.0), float(f["x"].max() + 1.0)
    head = (f'Lattice="{x1 - x0:.6f} 0 0 0 {2 * b + 2:.6f} 0 0 0 1" '
            f'Origin="{x0:.6f} {-b - 1:.6f} -0.5" pbc="F F F" '
            "Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3:omega:R:1:u:R:1:id:I:1 "
            f'Time={float(ds["sample_time"].values[sample]):.6g} '
            f'travel={float(ds["sample_travel"].values[sample]):.6g} '
            f'scene="{ds.attrs.get("title", "")}" units="d, sqrt(g d), sqrt(g/d)"')
    lines = [str(len(f["x"])), head]
    for i in range(len(f["x"])):
        kind = "S" if f["radius"][i] < 0.5 else "L"
        lines.append(f"{kind} {f['x'][i]:.6f} {f['y'][i]:.6f} 0 {f['radius'][i]:.4f} "
                     f"{f['vx'][i]:.6g} {f['vy'][i]:.6g} 0 {f['omega'][i]:.6g} "
                     f"{f['u'][i]:.6g} {int(f['grain'][i])}")
    return "\n".join(lines) + "\n"


def export(run: str, out: str, every: int | None = None, results: str = "results",
           picture: str | None = None) -> Path:
    """Write <out>/<scene>.extxyz (and the picture); returns the extxyz path."""
    path = run_path(run, results)
    ds = open_dataset(path, "simulate", require=REQUIRED)
    chosen = frames(ds, every)
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    dest = d / f"{path.stem}.extxyz"
    with atomic_path(dest) as tmp, open(tmp, "w") as fh:
        fh.writelines(extxyz_frame(frame_arrays(ds, s), ds, s) for s in chosen)
    if picture:
        from ..figures.grains import draw_grains

        draw_grains(frame_arrays(ds, chosen[-1]), float(ds.attrs["half_width"]),
                    f"{path.stem}, travel {float(ds['sample_travel'].values[chosen[-1]]):.1f} d",
                    Path(picture))
    ds.close()
    return dest
