#!/usr/bin/env bash
# #23 final: the commit (46c9b40, serial) against HEAD (xdist, -n auto = 2), back to
# back under the same load (two niced DEM jobs, which yield to pytest at nice 0).
# Usage: worktrees /work/t_old (46c9b40) and /work/t_new (HEAD) beside /work/main (its venv).
run() { cd /work/$2
  echo "== $1 $(git log --oneline -1 | cut -c1-50) start $(date -Is)"
  PYTHONPATH=/work/$2/workflow /usr/bin/time -o /work/suite10c_$1.time -f "TIME $1: %e s wall, %U s user, %S s sys" \
    /work/main/.venv/bin/python -m pytest -q -p no:cacheprovider > /work/suite10c_$1.log 2>&1
  echo "rc=$?"; tail -n 1 /work/suite10c_$1.log; cat /work/suite10c_$1.time; }
run old t_old
run new t_new
