#!/usr/bin/env bash
# Session 9: the README's two commands on a fresh clone (1c5e588), quiet machine (DEM jobs paused).
cd /work/repro9
echo "== set-up $(date -Is)"
/usr/bin/time -f "SETUP %e s wall, %U user" bash -c 'python3 -m venv .venv && .venv/bin/pip install -q -r environment.txt' 2>&1 | grep -v "^WARNING"
echo "== reproduction $(date -Is)"
/usr/bin/time -f "REPRO %e s wall, %U s user, %S s sys" .venv/bin/snakemake --cores 2 > /work/repro9_snakemake.log 2>&1
echo "rc=$? $(date -Is)"
tail -3 /work/repro9_snakemake.log
