# Is LAMMPS at 2b = 16 at the rigid limit under today's margins (2 x 2b)?  The preset's runs
# there (kn 1e4) have a median per-sample largest overlap of 1.6-1.7% of d, above the ~1% below
# which the 2b = 10 stiffness series found beta unchanged (overlaps scale as stress / kn, and the
# band's stress grows with b).  The same two seeds at kn 2e4 (dt 3.54e-4: the contact time
# shrinks as kn^-1/2), over config/lammps.yaml, on the same packings:
#   snakemake results/lammps_w16_kn2e4/fits/w16_t0_lid_free.nc --cores 2 \
#     --configfile config/lammps.yaml studies/lammps/kn/w16_kn2e4.yaml
run_name: lammps_w16_kn2e4
scenes:
  widths: [16]
simulate:
  lammps: {kn: 2.0e+4, dt: 3.54e-4}
