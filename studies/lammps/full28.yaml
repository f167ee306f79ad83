# LAMMPS in the experiment's own free-surface column at 2b = 28 (#: the second engine on the
# widths that decide the headline), over config/lammps.yaml: the 2b = 28 contact settings of
# w28.yaml (kn 3e4, dt 2.9e-4), 2 MPI ranks (studies/lammps/mpi_speed.md: 1.89x on this column),
# the band 2b above the plate as in studies/full_column's pymunk runs (the same packings).
#   snakemake results/lammps_full28/runs/w28_t0_full_free_s1.nc --cores 2 \
#     --configfile config/lammps.yaml studies/lammps/full28.yaml
run_name: lammps_full28
scenes:
  widths: [16, 28]              # 16: the model's calibration scene must exist
simulate:
  lammps: {kn: 3.0e+4, dt: 2.9e-4, ranks: 2}
pack:
  margin_widths: 1.0
