# The widths this study's reanalysis reads (studies/lammps/post/): config/lammps.yaml's 10 and 16
# (2 seeds x 4 windows, kn 1e4) and studies/lammps/w28.yaml's 28 (2 seeds, kn 3e4, dt 2.9e-4).
scenes:
  widths: [10, 16, 28]
