# The wall regime (issue 37, item 4), a second roughness: touching rods of diameter 0.5
# (half today's, so a grain sits higher in the notches) at the grains' contact friction 19.5,
# 4 seeds x 4 windows over config/widths.yaml (studies/wall/README.md):
#   snakemake --cores 1 --configfile config/widths.yaml studies/wall/fine.yaml
run_name: wall_fine
scenes:
  widths: [10, 16, 28]
  seeds: [1, 2, 3, 4]
physics:
  wall: {kind: rods, rod_diameter: 0.5, rod_spacing: 0.5}
