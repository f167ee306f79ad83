#!/usr/bin/env bash
# The README's set-up and main command on a fresh clone of one commit, timed (/usr/bin/time).
# Usage: studies/speed/default_repro.sh <commit> <clone dir> <log prefix>
# Run it on a quiet machine: its wall time goes into the README's preset table.
set -u
commit=$1; dir=$2; log=$3
git clone -q "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)" "$dir" && cd "$dir" && git checkout -q "$commit" || exit 2
echo "== $(git log --oneline -1 | cut -c1-70)"
echo "== set-up $(date -Is)"
/usr/bin/time -f "SETUP %e s wall, %U s user" bash -c 'python3 -m venv .venv && .venv/bin/pip install -q -r environment.txt' 2>&1 | grep -v "^WARNING"
echo "== reproduction $(date -Is)"
/usr/bin/time -o "${log}_time.txt" -f "REPRO %e s wall, %U s user, %S s sys" .venv/bin/snakemake --cores 2 > "${log}_snakemake.log" 2>&1
echo "rc=$? $(date -Is)"
tail -3 "${log}_snakemake.log"; cat "${log}_time.txt"
