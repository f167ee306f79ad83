# Beyond the paper's widths (issue 38, item 6): the pipeline's periodic scene at 2b = 64, two
# seeds first (errors from the seed-level variance of the nearest width, 44), over
# config/periodic.yaml (its numerics: V = 0.1 and the stiffest contact tier from 2b = 40):
#   snakemake --cores 1 --configfile config/periodic.yaml studies/periodic/beyond.yaml \
#     -- results/periodic_beyond/fits/w64_t0_periodic_free.nc
run_name: periodic_beyond
scenes:
  widths: [64]
  seeds: [1, 2]
model:
  calibration_width: 64
