"""Where across the channel the momentum deficit sits: the signed balance
(d tau/dy)/cos(theta) - 1 fitted over |y| <= b - e for wall exclusions e = 1 ... 8 d, per width,
mean over seeds +- their standard error (the production value is e = 2).  A uniform column
(eq. 2) gives 0 at every e; a deficit that grows towards the centre says the central plug
still carries part of its weight through sigma_xx changing along the flow.

    python studies/margins/balance_core.py [STUDY]   # writes STUDY/balance_core.md
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from chuteflow.lab import campaign as errors
from chuteflow.lab import open_dataset

HERE = Path(__file__).resolve().parent
EXCLUSIONS = (1, 2, 4, 6, 8)


def table(study: Path) -> str:
    rows = ["| 2b | seeds | " + " | ".join(f"e = {e} d" for e in EXCLUSIONS)
            + " | widest e − e = 1 (paired) |", "|---|---|" + "---|" * (len(EXCLUSIONS) + 1)]
    for prof_path in sorted((study / "profiles").glob("w*_t0_lid_free.nc"),
                            key=lambda p: int(p.stem[1:].split("_")[0])):
        prof = open_dataset(prof_path)
        b = float(prof.attrs["half_width"])
        seeds = prof["seed"].values
        cells, per_e = [], []
        for e in EXCLUSIONS:
            if e >= b - 1:
                cells.append("—")
                continue
            mb = errors.window_balance(prof, e)
            per = np.array([mb[seeds == s].mean() for s in np.unique(seeds)])
            per_e.append(per)
            cells.append(f"{100 * per.mean():+.1f} ± {100 * per.std(ddof=1) / math.sqrt(len(per)):.1f}")
        # the same seeds at both exclusions: the change towards the centre, with its own error
        diff = per_e[-1] - per_e[0]
        cells.append(f"{100 * diff.mean():+.1f} ± {100 * diff.std(ddof=1) / math.sqrt(len(diff)):.1f}")
        rows.append(f"| {2 * b:g} | {len(np.unique(seeds))} | " + " | ".join(cells) + " |")
    return ("Signed momentum balance (%) fitted over |y| ≤ b − e, mean over seeds ± their "
            "standard error (`python studies/margins/balance_core.py`; the production value "
            "is e = 2 d).\n\n" + "\n".join(rows) + "\n")


if __name__ == "__main__":
    study = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE
    (study / "balance_core.md").write_text(table(study))
    print((study / "balance_core.md").read_text(), end="")
