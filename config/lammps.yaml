# The second engine on the vertical bins it is tested at: LAMMPS (GRANULAR, soft contacts;
# README "Engines") at 2b = 10 and 16, 2 seeds x 4 windows, through every stage
# (an overlay on config/config.yaml; the same pymunk packings).
#   snakemake --cores 2 --configfile config/lammps.yaml
run_name: lammps                # results/lammps/: beside the default run's results/
scenes:
  widths: [10, 16]
  tilts: []
  seeds: [1, 2]
  blocked_widths: []

simulate:
  engine: lammps
  measure_windows: 4
