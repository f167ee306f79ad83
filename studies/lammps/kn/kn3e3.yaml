# The stiffness series (docs/reference.md "Physics and numerics", Engines): LAMMPS at 2b = 10 (the target below), kn = 3.0e+3
# (dt 5.0e-4), 2 seeds x 4 windows, over config/lammps.yaml.  Softer than the rigid limit: at
# the production guard (overlap_max 0.03) it stops at t = 10 (3.1% of d), so this point runs
# with the guard at 8% to show which way softness moves the answer.
#   snakemake results/lammps_kn3e3/fits/w10_t0_lid_free.nc --cores 1 \
#     --configfile config/lammps.yaml studies/lammps/kn/kn3e3.yaml
run_name: lammps_kn3e3
simulate:
  lammps: {kn: 3.0e+3, dt: 5.0e-4}
  overlap_max: 0.08
pack:
  margin_widths: 1.0            # as these runs had (the default was 1.0 then; now 2.0)
