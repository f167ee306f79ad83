# LAMMPS at 2b = 28 (lid scene, margins 2b, the same pymunk packings as the widths campaign's
# seeds 1-2), over config/lammps.yaml: kn 3e4 (the lid stress is ~2.8x that of 2b = 10, and
# overlaps scale as stress / kn: kn 1e4 would reach the 3% guard), dt 2.9e-4 (kn^-1/2).
#   snakemake results/lammps_w28/fits/w28_t0_lid_free.nc --cores 1 \
#     --configfile config/lammps.yaml studies/lammps/w28.yaml
run_name: lammps_w28
scenes:
  widths: [16, 28]
simulate:
  lammps: {kn: 3.0e+4, dt: 2.9e-4}
pack:
  margin_widths: 1.0            # as these runs had (the default was 1.0 then; now 2.0)
