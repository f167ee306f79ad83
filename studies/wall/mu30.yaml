# The wall regime (issue 37, item 4): the grain-rod contact friction at 30 deg (the default is
# the grains' 19.5), today's rods (touching, diameter 1), 4 seeds x 4 windows over
# config/widths.yaml (studies/wall/README.md):
#   snakemake --cores 1 --configfile config/widths.yaml studies/wall/mu30.yaml
run_name: wall_mu30
scenes:
  widths: [10, 16, 28]
  seeds: [1, 2, 3, 4]
physics:
  wall_friction_angle_deg: 30
