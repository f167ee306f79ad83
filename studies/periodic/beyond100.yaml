# Beyond the paper's widths (issue 38, item 6): the pipeline's periodic scene at 2b = 100, one
# seed first (errors from the seed-level variance of 2b = 44), over config/periodic.yaml:
#   snakemake --cores 1 --configfile config/periodic.yaml studies/periodic/beyond100.yaml \
#     -- results/periodic_beyond/fits/w100_t0_periodic_free.nc
run_name: periodic_beyond
scenes:
  widths: [100]
  seeds: [1]
model:
  calibration_width: 100
