"""A study's series of cells (studies/rheology/, studies/periodic/): run each cell whose
file does not exist yet, so that a killed series resumes where it stopped."""
from __future__ import annotations

from pathlib import Path


def blocks(spec: dict, key: str, cell_key: str, vary: tuple[str, str] | None = None):
    """(cell, contact) of every cell a series file's `key` list names: each block's seeds,
    times, with `vary` = (list key, cell key), the values that block lists, over the file's
    `cell_key` and `contact` defaults."""
    for block in spec.get(key, []):
        for seed in block["seeds"]:
            for value in (block[vary[0]] if vary else [None]):
                cell = {**spec.get(cell_key, {}), **block.get("cell", {}), "seed": seed}
                if vary:
                    cell[vary[1]] = value
                yield cell, {**spec["contact"], **block.get("contact", {})}


def run_missing(jobs, out: Path, only=None, progress=print) -> list[str]:
    """Run the (name, run, cell, contact) jobs whose out/<name>.nc is missing (and, with
    `only`, whose name is listed); `run(cell, contact, path, progress=...)` writes the file.
    Returns the names run."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = []
    for name, run, cell, contact in jobs:
        path = out / f"{name}.nc"
        if (only and name not in only) or path.exists():
            continue
        progress(f"--- {name}")
        run(cell, contact, path, progress=progress)
        done.append(name)
    return done
