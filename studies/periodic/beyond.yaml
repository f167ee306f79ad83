# Beyond the paper's widths (issue 38, item 6): the periodic column at 2b = 64, two seeds first,
# at the 2b = 44 cell's numerics (V = 0.1, the stiffer contact tier), L = 2b
# (studies/periodic/README.md):
#   python studies/periodic/run_series.py studies/periodic/beyond.yaml
contact: {kn: 5.0e+4, kt_ratio: 0.2857, restitution: 0.1, dt: 2.25e-4, skin: 0.2}
cell: {settle_travel: 20.0, window_travel: 10.0, windows: 4}
series:
  - {cell: {width: 64, length: 64, plate_speed: 0.1}, seeds: [1, 2]}
