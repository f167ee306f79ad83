# CI smoke: every stage for real on tiny scenes (two widths, one tilt), 2 cores, < 3 min.
scenes:
  widths: [8, 10]
  tilts: [0, 45]
  tilt_width: 8
  seeds: [1]
  column: lid
  blocked_widths: []

physics:
  grain_diameters: [0.8, 1.2]
  fraction_small: 0.5
  friction_angle_deg: 19.5
  wall_friction_angle_deg: 19.5
  plate_friction_angle_deg: 19.5
  restitution: 0.0

pack:
  packed_fraction: 0.82
  loose_fraction: 0.45
  damping: 0.5
  measure_height: 6
  margin_min: 4
  margin_widths: 0.5
  margin_max: 1.0e+6
  full_height: 480
  full_janssen_lengths: null
  full_k_mu: 0.28
  check_interval: 0.5
  max_settle_time: 200
  ke_tol: 1.0e-6
  calm_checks: 2
  overlap_max: 0.1
  numerics: {dt: 0.01, iterations: 15, collision_slop: 0.005, collision_bias: 0.001,
             # packings as before (pack is 3% of the cost)
             spatial_order: false, spatial_hash_above: null, threads: 1}

simulate:
  plate_speed: 0.1
  engine: pymunk
  lammps: {kn: 1.0e+4, kt_ratio: 0.2857, restitution: 0.1, dt: 5.0e-4, skin: 0.2}
  lammps_wide: [{min_width: 24, kn: 3.0e+4, dt: 2.9e-4}, {min_width: 40, kn: 5.0e+4, dt: 2.25e-4}]
  numerics: {dt: 0.01, iterations: 15, collision_slop: 0.005, collision_bias: 0.001,
             # memory order along the channel; spatial hash above 2,000 grains (studies/speed/)
             spatial_order: true, spatial_hash_above: 2000, threads: 1,
             # drop a separated contact at once: re-formed contacts otherwise report (and
             # may apply) stale impulses, and the band's force budget does not close
             collision_persistence: 1}
  sample_travel: 0.25
  window_travel: 3.0
  min_travel: 4.0
  measure_windows: 2
  max_travel: 30.0
  steady_flux_tol: 0.05
  steady_loss_tol: 0.15
  steady_profile_tol: 0.2
  steady_bin_width: 1.0
  jam_top_speed: 0.1            # column top slower than this (x V) after min_travel ...
  jam_windows: 3                #   ... for this many windows: arched and jammed, the run stops
  janssen_k_mu: 0.35
  lid_servo: {gain: 1.0, balance_tol: 0.06, max_change: 0.5}
  gravity_scale: 1.0
  precision: {beta_se: 0.0, u_se: 0.0}  # measure until these standard errors (0: off; presets: config/paper.yaml)
  overlap_max: 0.1
  overlap_spike_factor: 2.0
  ke_max: 1.0
  no_flow_flux: 0.3
  progress_seconds: 5

profile:
  kernel: gaussian
  kernel_width: 0.5
  bin_width: 1.0
  grid_spacing: 0.25
  box_width: 1.5
  fluct_cells: [1.5, 3.0]
  allow_unsteady: false
  flux_tol: 0.05
  wall_exclusion: 1.5

fit:
  n_boot: 50
  bootstrap_seed: 0
  weighting: none                 # equal weights: the misfit dominates the noise, and weights from
                                  #   a run's own windows bias beta up with few windows (+0.22 d at 44)
  smooth_bins: 5
  seed_variance: null              # the widths campaign's, once it exists

model:
  calibration_width: 8
  calibration_tilt: 0
  phi_source: config
  phi_deg: 18.0
  global_fit: false

ngf:                            # nonlocal granular fluidity, beside eq. 4
  phi_deg: 18.0
  stresses: closed_form         # closed_form (eq. 3/8) or measured (DEM profiles)
  grid_points: 801

tradeoff:
  reference: reference
  points:
    - {name: reference, width: 8, overrides: {simulate.numerics.dt: 0.005}}
    - {name: default, width: 8}
    - {name: extreme_dt_0.1, width: 8, overrides: {simulate.numerics.dt: 0.1, simulate.numerics.iterations: 1}}
    - {name: kernel_1.0, width: 8, overrides: {profile.kernel_width: 1.0}}   # reuses default's run
    - {name: windows_1, width: 8, windows: 1}                               # reuses default's run

figures:
  dpi: 80
  snapshot_seed: 1
