# The rate series (issue 37, item 3): the lid scene at plate speed V = 0.1 sqrt(g d), 8 seeds x 4
# windows, over config/widths.yaml (studies/rate/README.md):
#   snakemake --cores 1 --configfile config/widths.yaml studies/rate/V0.1.yaml
run_name: rate_V0.1
scenes:
  widths: [10, 16, 28]
  seeds: [1, 2, 3, 4, 5, 6, 7, 8]
simulate:
  plate_speed: 0.1
