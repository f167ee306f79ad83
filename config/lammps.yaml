# The second engine on the paper's vertical bins: LAMMPS (GRANULAR, soft contacts;
# docs/engines.md) at 2b = 10-44, 2 seeds x 4 windows, through every stage (an overlay on
# config/config.yaml; the same pymunk packings; each width's contact stiffness from
# simulate.lammps_wide):
#   snakemake --cores 2 --configfile config/lammps.yaml
# and only the fits of 2b = 10 and 16, a quick check (minutes):
#   snakemake --cores 2 results/lammps/fits/w10_t0_lid_free.nc \
#     results/lammps/fits/w16_t0_lid_free.nc --configfile config/lammps.yaml
run_name: lammps                # results/lammps/: beside the default run's results/
scenes:
  widths: [10, 16, 28, 44]
  tilts: []
  seeds: [1, 2]
  blocked_widths: []

simulate:
  engine: lammps
  measure_windows: 4
