# LAMMPS in the experiment's own free-surface column at 2b = 44 (#25: the second engine on the
# widths that decide the headline), over config/lammps.yaml: kn 5e4 (overlaps scale as
# stress / kn and the band's stress at 44 is ~1.6x that of 28, where kn 3e4 held them at the
# rigid limit), dt 2.25e-4 (kn^-1/2 from 1e4's 5e-4), the band 2b above the plate as in
# studies/full_column's pymunk runs (the same packings, 16,709 grains).
#   snakemake results/lammps_full44/runs/w44_t0_full_free_s1.nc --cores 2 \
#     --configfile config/lammps.yaml studies/lammps/full44.yaml
run_name: lammps_full44
scenes:
  widths: [16, 44]              # 16: the model's calibration scene must exist
simulate:
  lammps: {kn: 5.0e+4, dt: 2.25e-4, ranks: 2}
pack:
  margin_widths: 1.0
