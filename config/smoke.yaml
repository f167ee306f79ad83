# The smoke preset: every stage for real on tiny scenes (2b = 8 and 10, 8 tilted by 45°), one
# seed, in about a minute on 2 cores (studies/speed/presets.md). An overlay on
# config/config.yaml: only what differs from the default is here.
#   snakemake --cores 2 --configfile config/smoke.yaml
scenes:
  widths: [8, 10]
  tilts: [0, 45]
  tilt_width: 8
  seeds: [1]
pack:                           # a short band close to the ends: a small column to settle
  measure_height: 6
  margin_min: 4
  margin_widths: 0.5
  full_janssen_lengths: null
  max_settle_time: 200
  ke_tol: 1.0e-06
  calm_checks: 2
  numerics: {iterations: 15}
simulate:                       # fast and coarse: twice the plate speed, short windows
  plate_speed: 0.1
  numerics: {dt: 0.01, iterations: 15}
  window_travel: 3.0
  min_travel: 4.0
  measure_windows: 2
  max_travel: 30.0
  steady_flux_tol: 0.05
  steady_loss_tol: 0.15
  steady_profile_tol: 0.2
  overlap_max: 0.1
  progress_seconds: 5
profile:
  fluct_cells: [1.5, 3.0]
  flux_tol: 0.05
  wall_exclusion: 1.5
fit:
  n_boot: 50
  seed_variance: null           # no campaign at these widths
model:                          # the calibration scene is a smoke scene; phi as configured
  calibration_width: 8
  phi_source: config
ngf:
  stresses: closed_form         # (eq. 3/8): tiny bins' measured stresses are too noisy
tradeoff:                       # a few points of the trade study, at 2b = 8
  reference: reference
  points:
    - {name: reference, width: 8, overrides: {simulate.numerics.dt: 0.005}}
    - {name: default, width: 8}
    - {name: extreme_dt_0.1, width: 8, overrides: {simulate.numerics.dt: 0.1, simulate.numerics.iterations: 1}}
    - {name: kernel_1.0, width: 8, overrides: {profile.kernel_width: 1.0}}   # reuses default's run
    - {name: windows_1, width: 8, windows: 1}                               # reuses default's run
figures:
  dpi: 80
