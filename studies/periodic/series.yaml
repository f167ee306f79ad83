# The fully developed (periodic) column against the lid scene (studies/periodic/README.md).
# contact: the LAMMPS engine's, with its stiffer tiers at 2b >= 24 and 40
# (config/config.yaml simulate.lammps, lammps_wide); the period L is at least 2b and 20 d
# (the lid scene's band).
contact: {kn: 1.0e+4, kt_ratio: 0.2857, restitution: 0.1, dt: 5.0e-4, skin: 0.2}
cell: {settle_travel: 20.0, window_travel: 10.0, windows: 4}
series:
  - {cell: {width: 16, length: 20, plate_speed: 0.05}, seeds: [1, 2, 3, 4]}
  - {cell: {width: 44, length: 44, plate_speed: 0.1}, seeds: [1, 2, 3, 4],
     contact: {kn: 5.0e+4, dt: 2.25e-4}}
