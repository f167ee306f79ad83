"""LAMMPS in the experiment's own free-surface column against pymunk's, same packings.

    PYTHONPATH=workflow python studies/lammps/full_column.py RESULTS

RESULTS holds LAMMPS runs `runs/w*_t0_full_free_s*.nc` (`full28.yaml`). Each finished run is
coarse-grained window by window into studies/lammps/full_column/windows/ (as
studies/widths/collect.py does for the campaigns), its group profile and fit are made with the
widths campaign's seed-level variance for the errors (few seeds), and compare.md puts it
beside pymunk's free-surface column (studies/full_column, the same packings) and pymunk's lid
scene with the band as far from the plate (studies/widths, 8 seeds): each quantity with its
reported error and z = (LAMMPS - pymunk) / combined error (the band's stresses with seed-level
errors, as studies/full_column/compare.py gives them). Also figures/u_full_lammps_pymunk.png.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from chuteflow.lab import campaign, keeping_unchanged_files, open_dataset, u_side_by_side
from chuteflow.lab import scenes as full_compare

HERE = Path(__file__).resolve().parent
STUDIES = HERE.parent

OUT = HERE / "full_column"


def main(argv=None) -> int:
    with keeping_unchanged_files():   # a re-collect rewrites only what moved
        return _main(argv)


def _main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("results", type=Path)
    ap.add_argument("--config", type=Path, default=Path("config/config.yaml"))
    a = ap.parse_args(argv)
    cfg = campaign.load_config(a.config)
    campaign.collect_runs(a.results, cfg, OUT, pattern="w*_t0_full_free_s*.nc")
    cfg["fit"]["seed_variance"] = str(STUDIES / "widths" / "seed_variance.nc")
    groups: dict[str, list[Path]] = {}
    for f in sorted((OUT / "windows").glob("*.nc")):
        groups.setdefault(f.stem.rsplit("_s", 1)[0], []).append(f)
    text = ["# LAMMPS in the free-surface column against pymunk\n",
            ("Made by `python studies/lammps/full_column.py <results>`; errors are the reported "
             "ones (few seeds: the widths campaign's seed-level variance model; the band's "
             "stresses from seed means, with the widths campaign's between-seed sd over "
             "√n below 3 seeds, as `studies/full_column/compare.py` gives them); "
             "z = (LAMMPS − pymunk) / combined error.\n")]
    for g, files in sorted(groups.items()):
        campaign.assemble_group(cfg, OUT, g, files, cfg["fit"])
        lmp_fit = open_dataset(OUT / "fits" / f"{g}.nc")
        lmp_prof = open_dataset(OUT / "profiles" / f"{g}.nc")
        n = int(lmp_fit.attrs["n_seeds"])
        text.append(f"\n## 2b = {lmp_fit.attrs['width']:g}: {n} LAMMPS seed(s)\n")
        against = [(STUDIES / "full_column", g, "pymunk's free-surface column, same packings"),
                   (STUDIES / "widths", g.replace("_full_", "_lid_"),
                    "pymunk's lid scene, the band 2b from the plate")]
        for folder, group, what in against:
            ref_fit = open_dataset(folder / "fits" / f"{group}.nc")
            ref_prof = open_dataset(folder / "profiles" / f"{group}.nc")
            # the band's stresses' between-seed sd: the widths campaign's (8 seeds, the band
            # 2b from the plate as in the free column), not pymunk's 2-seed free column's
            widths_prof = open_dataset(STUDIES / "widths" / "profiles"
                                       / f"{g.replace('_full_', '_lid_')}.nc")
            table, equal, stresses_equal = full_compare.compare(lmp_fit, ref_fit, lmp_prof,
                                                                ref_prof, sd_prof=widths_prof)
            table = table.replace("| quantity | lid scene | free-surface column | z |",
                                  "| quantity | pymunk | LAMMPS | z |", 1)
            verdict = ("agree within 2σ" if equal and stresses_equal
                       else "differ somewhere (|z| > 2 above)")
            text.append(f"\n### Against {what} (`studies/{folder.name}`, "
                        f"{ref_fit.attrs['n_seeds']} seeds)\n\n{table}\nEvery quantity: "
                        f"{verdict}{' — one LAMMPS seed: not a verdict' if n < 2 else ''}.\n")
    # one panel a width (a figure a width would overwrite the others')
    (OUT / "figures").mkdir(parents=True, exist_ok=True)
    seeds = {g: f"LAMMPS {len(files)} seed(s), pymunk "
                f"{open_dataset(STUDIES / 'full_column' / 'fits' / f'{g}.nc').attrs['n_seeds']}"
             for g, files in groups.items()}
    u_side_by_side(sorted(groups), [(OUT, "LAMMPS", "-"),
                                    (STUDIES / "full_column", "pymunk", "--")],
                   OUT / "figures" / "u_full_lammps_pymunk.png",
                   "u(y), free-surface column: LAMMPS (soft)\nagainst pymunk (rigid), "
                   "the same packings; bands ±2 s.e.",
                   subtitle=lambda g: seeds[g])
    (OUT / "compare.md").write_text("".join(text))
    print("".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
