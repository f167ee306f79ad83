# The stiffness series (docs/reference.md "Physics and numerics", Engines): LAMMPS at 2b = 10 (the target below), kn = 1.0e+5
# (dt 1.6e-4: the contact time shrinks as kn^-1/2), 2 seeds x 4 windows, over config/lammps.yaml.
#   snakemake results/lammps_kn1e5/fits/w10_t0_lid_free.nc --cores 1 \
#     --configfile config/lammps.yaml studies/lammps/kn/kn1e5.yaml
run_name: lammps_kn1e5
simulate:
  lammps: {kn: 1.0e+5, dt: 1.6e-4}
pack:
  margin_widths: 1.0            # as these runs had (the default was 1.0 then; now 2.0)
