"""Where the time of a reproduction went, per rule, from Snakemake's benchmark files.

    python studies/speed/summarise.py [results/benchmarks]
"""
import csv
import sys
from collections import defaultdict
from pathlib import Path


def main(root="results/benchmarks"):
    rows = defaultdict(list)
    for f in Path(root).rglob("*.tsv"):
        with open(f) as fh:
            rec = next(csv.DictReader(fh, delimiter="\t"))
        rule = f.parent.relative_to(root).as_posix()   # e.g. simulate, tradeoff/runs
        rows[rule].append((float(rec["s"]), float(rec.get("max_rss") or 0), f.stem))
    total = sum(s for v in rows.values() for s, _, _ in v)
    print(f"{'rule':<14} {'jobs':>4} {'sum s':>9} {'share':>6} {'max s':>8} {'max RSS MB':>10}  slowest")
    for rule, v in sorted(rows.items(), key=lambda kv: -sum(s for s, _, _ in kv[1])):
        s = sum(x[0] for x in v)
        slow = max(v)
        print(f"{rule:<14} {len(v):>4} {s:>9.1f} {100 * s / total:>5.1f}% {slow[0]:>8.1f} "
              f"{max(x[1] for x in v):>10.0f}  {slow[2]}")
    print(f"total job time {total:.0f} s = {total / 3600:.2f} core-hours")
    sim = sum(x[0] for x in rows.get("simulate", []))
    prof = sum(x[0] for x in rows.get("profile", []))
    if sim:
        print(f"coarse-graining / simulating = {prof / sim:.3f}")


if __name__ == "__main__":
    main(*sys.argv[1:])
