# The simple-shear series (studies/rheology/README.md): mu(I) and phi(I) of the chute's disks.
# contact: the LAMMPS engine's (config/config.yaml simulate.lammps); at P = 20, kn/(P d) = 500,
# inside the range the chute's rigid-limit series validated.
contact: {kn: 1.0e+4, kt_ratio: 0.2857, restitution: 0.1, dt: 5.0e-4, skin: 0.2}
cell: {n_grains: 1000, strain: 8.0, settle_strain: 2.0, sample_strain: 0.02}
series:
  - {cell: {pressure: 20.0}, seeds: [1], inertial_numbers: [0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001]}
  # the second pressure at the same kn (kn/(P d) = 200): the rigid limit's check
  - {cell: {pressure: 50.0}, seeds: [1], inertial_numbers: [0.1, 0.01, 0.001]}
  # a second realisation: do the block errors cover what another seed gives?
  - {cell: {pressure: 20.0}, seeds: [2], inertial_numbers: [0.1, 0.01, 0.002]}
# the creep test (KolmogorovCell): the nonlocal amplitude A from the plugs between the
# flowing layers (studies/rheology/README.md)
kolmogorov_cell: {n_grains: 1000, aspect: 2.0, duration: 1500.0, settle_time: 300.0}
kolmogorov:
  - {cell: {pressure: 20.0}, seeds: [1, 2], mu_max: [0.36]}
  - {cell: {pressure: 20.0}, seeds: [1], mu_max: [0.32]}
