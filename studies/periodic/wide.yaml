# The periodic column at the narrow and middle widths, for the equivalence at every width
# (issue 38, item 4), and 2b = 44 at other walls (issue 37, item 4): the grain-rod contact
# friction `wall_friction_deg`, as the lid scene's physics.wall_friction_angle_deg
# (studies/periodic/README.md, studies/wall/README.md).
#   python studies/periodic/run_series.py studies/periodic/wide.yaml
contact: {kn: 1.0e+4, kt_ratio: 0.2857, restitution: 0.1, dt: 5.0e-4, skin: 0.2}
cell: {settle_travel: 20.0, window_travel: 10.0, windows: 4}
series:
  - {cell: {width: 10, length: 20, plate_speed: 0.05}, seeds: [1, 2, 3, 4]}
  - {cell: {width: 44, length: 44, plate_speed: 0.1, wall_friction_deg: 10}, seeds: [1, 2],
     contact: {kn: 5.0e+4, dt: 2.25e-4}}
  - {cell: {width: 28, length: 28, plate_speed: 0.05}, seeds: [1, 2, 3, 4],
     contact: {kn: 3.0e+4, dt: 2.9e-4}}
