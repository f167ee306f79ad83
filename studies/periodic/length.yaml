# The period's length (issue 38, item 1): the periodic column at 2b = 16 with L = 64 d,
# three times the default max(2b, 20), two seeds, over config/periodic.yaml. Its run files
# give the along-flow correlation of the velocity and stress fields up to 32 d, and its
# widths the check that L = 20 is long enough (studies/periodic/length.py):
#   snakemake --cores 1 --configfile config/periodic.yaml studies/periodic/length.yaml \
#     -- results/periodic_length/fits/w16_t0_periodic_free.nc
run_name: periodic_length
scenes:
  widths: [16]
  seeds: [1, 2]
simulate:
  periodic: {length: 64}
