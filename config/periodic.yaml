# The fully developed column (scenes.column: periodic): the paper's vertical bins, periodic
# along the flow, no plate, lid or ends (LAMMPS; docs/reference.md, studies/periodic/), 4 seeds
# x 4 windows through every stage; each width's contact stiffness from simulate.lammps_wide.
# An overlay on config/config.yaml:
#   snakemake --cores 2 --configfile config/periodic.yaml
# One width's fit only:
#   snakemake --cores 2 results/periodic/fits/w16_t0_periodic_free.nc --configfile config/periodic.yaml
run_name: periodic              # results/periodic/: beside the default run's results/
scenes:
  widths: [10, 16, 28, 44]
  tilts: []
  seeds: [1, 2, 3, 4]
  column: periodic
  blocked_widths: []
simulate:
  engine: lammps
  measure_windows: 4
