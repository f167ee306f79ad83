# The rate series at 2b = 44 on the periodic column (issue 37, item 3): V = 0.05 beside the
# series.yaml cells at V = 0.1, four seeds (two first), the 2b = 44 contact tier (studies/rate/README.md):
#   python studies/periodic/run_series.py studies/periodic/rate.yaml
contact: {kn: 5.0e+4, kt_ratio: 0.2857, restitution: 0.1, dt: 2.25e-4, skin: 0.2}
cell: {settle_travel: 20.0, window_travel: 10.0, windows: 4}
series:
  - {cell: {width: 44, length: 44, plate_speed: 0.05}, seeds: [1, 2, 3, 4]}
