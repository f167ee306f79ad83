# The rate series (issue 37, item 3): the lid scene at plate speed V = 0.05 sqrt(g d), 8 seeds x 4
# windows, over config/widths.yaml (studies/rate/README.md):
#   snakemake --cores 1 --configfile config/widths.yaml studies/rate/V0.05.yaml
run_name: rate_V0.05
scenes:
  widths: [16]
  seeds: [1, 2, 3, 4, 5, 6, 7, 8]
simulate:
  plate_speed: 0.05
