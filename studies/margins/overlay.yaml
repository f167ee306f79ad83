# The band's distance from plate and lid at the wide bins: margins of 2 x 2b instead of 2b
# (over config/widths.yaml), to test whether the core momentum-balance deficit at 2b = 28 and 44
# is the plate's and lid's imprint on sigma_x(y) (studies/full_column: it reaches 1.5-2 x 2b).
#   snakemake results/widths/runs/w28_t0_lid_free_s{1..4}.nc --cores 1 \
#     --configfile config/widths.yaml studies/margins/overlay.yaml
pack:
  margin_widths: 2.0
