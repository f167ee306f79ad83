# The smoke run of the periodic column: every stage on tiny periodic scenes (2b = 8 and 10,
# one seed; LAMMPS), an overlay on config/smoke.yaml:
#   snakemake --cores 2 --configfile config/smoke.yaml config/smoke_periodic.yaml
run_name: smoke_periodic
scenes:
  tilts: []
  column: periodic
simulate:
  engine: lammps
  periodic: {min_length: 10, settle_travel: 6.0, servo_travel: 1.0, drag_tolerance: 0.3}
