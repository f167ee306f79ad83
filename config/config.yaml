# Full reproduction of Pouliquen & Gutfraind (1996): four widths, four tilts.
# The one source of every default: a --configfile is merged over this file. Every key is
# documented in config/schema/config.schema.yaml and config/README.md (generated from it).
run_name: ""                    # results root: results/ ("") or results/<run_name>/
scenes:
  widths: [10, 16, 28, 44]      # 2b in mean grain diameters d (paper Fig. 5)
  tilts: [0, 33, 45, 59.2]      # theta in degrees, at tilt_width (paper Fig. 13)
  tilt_width: 16
  seeds: [1, 2]
  column: lid                   # lid: short column under the saturated Janssen stress
  blocked_widths: []            # rotation-blocked variant (paper section IV)
  blocked_margin_widths: 1.0    # its band 2b from the ends, packings of its own: with the band
                                #   2 x 2b from them [16] jams (studies/blocked/)

physics:
  grain_diameters: [0.8, 1.2]   # 2 mm and 3 mm rods over d = 2.5 mm
  fraction_small: 0.5           # by number
  friction_angle_deg: 19.5      # grain-grain contact friction (aluminium)
  wall_friction_angle_deg: 19.5 # grain-wall-rod contact friction
  wall: {kind: rods, rod_diameter: 1.0, rod_spacing: 1.0}  # touching rods (rods | flat)
  plate_friction_angle_deg: 19.5
  restitution: 0.0

pack:
  packed_fraction: 0.82
  loose_fraction: 0.45
  damping: 0.5                  # velocity kept per time unit while raining down
  measure_height: 20            # height of the measured band (d)
  margin_min: 8                 # band-to-lid and band-to-plate distance: max(margin_min,
  margin_widths: 2.0            #   margin_widths * 2b); 2 x 2b: the ends' imprint on sigma_x(y)
                                #   fades (studies/margins: 2b moves the balance at 28, 44, beta at 44)
  margin_max: 1.0e+6            # cap on the margin (d): none
  full_height: 480              # the experiment's column, for column: full with no Janssen sizing
  full_janssen_lengths: 4       # column: full = band + 4 Janssen lengths b/(K mu) above it
  full_k_mu: 0.28               #   (K mu measured by the lid servo at 2b = 28 and 44)
  check_interval: 0.5
  max_settle_time: 400
  ke_tol: 1.0e-7
  calm_checks: 3
  overlap_max: 0.1
  numerics: {dt: 0.01, iterations: 20, collision_slop: 0.005, collision_bias: 0.001,
             # packings as before (pack is 3% of the cost)
             spatial_order: false, spatial_hash_above: null, threads: 1}

simulate:
  plate_speed: 0.05             # V in sqrt(g d)
  engine: pymunk                # pymunk (rigid contacts) or lammps (soft, GRANULAR; docs/engines.md)
  # the LAMMPS engine's contacts (gran/hooke/history); pymunk's `numerics` do not apply to it.
  # kn 1e4: mean overlap 0.1-0.2% of d at the lid load of 2b = 8-10 (max 1%); dt 5e-4 resolves
  # the lightest pair's contact (two 0.8 d grains) in ~35 steps
  lammps: {kn: 1.0e+4, kt_ratio: 0.2857, restitution: 0.1, dt: 5.0e-4, skin: 0.2}
  # wider bins, stiffer contacts (overlaps go as stress / kn, the stress as b): kn 3e4 held
  # the rigid limit at 2b = 28 (studies/lammps: lid and free column), 5e4 at 44 (its free
  # column); dt as kn^-1/2
  lammps_wide: [{min_width: 24, kn: 3.0e+4, dt: 2.9e-4}, {min_width: 40, kn: 5.0e+4, dt: 2.25e-4}]
  # scenes.column: periodic (the fully developed column; LAMMPS): the period L = max(2b, 20)
  # by default; the walls' load servo settles over 20 d and must bring the drag to the
  # weight within 15% (the studies' cells: studies/periodic/README.md)
  periodic: {length: null, min_length: 20, settle_travel: 20.0, servo_travel: 5.0,
             servo_gain: 0.5, servo_max_change: 0.3, k_mu_start: 0.3, drag_tolerance: 0.15,
             fill_fraction: 0.815, rod_density: 5.0}
  # dt 0.02: same u(y) error as 0.01 at 0.36x the cost (the trade study: studies/speed/)
  numerics: {dt: 0.02, iterations: 20, collision_slop: 0.005, collision_bias: 0.001,
             # memory order along the channel; spatial hash above 2,000 grains (studies/speed/)
             spatial_order: true, spatial_hash_above: 2000, threads: 1,
             # drop a separated contact at once: re-formed contacts otherwise report (and
             # may apply) stale impulses, and the band's force budget does not close
             collision_persistence: 1}
  # 2b >= 40: the lid stress grows with b, so dt 0.02 trips the overlap guard (dt 0.01), and
  # the plate at twice plate_speed keeps about the inertial number of the narrower bins at
  # half the cost (the rate series: studies/rate/README.md)
  wide_numerics: {min_width: 40, dt: 0.01, plate_speed_scale: 2.0}
  # a free-surface column at dt 0.02 trips the 3% overlap guard at its start (2b = 28)
  full_numerics: {dt: 0.01}
  sample_travel: 0.25           # plate travel between samples (d)
  window_travel: 10.0           # plate travel per measurement window (d)
  min_travel: 20.0              # the paper's 5 cm before steady state can be declared
  measure_windows: 3
  max_travel: 150.0
  steady_flux_tol: 0.02
  steady_loss_tol: 0.1            # a measured window this far off eq. 1 withdraws steady state
  steady_profile_tol: 0.08
  steady_bin_width: 1.0
  jam_top_speed: 0.1            # column top slower than this (x V) after min_travel ...
  jam_windows: 3                #   ... for this many windows: arched and jammed, the run stops
  janssen_k_mu: 0.35            # K tan(delta_eff): the lid's first load (measured at 2b = 16:
                                #   studies/archive/README_2026-12-14.md)
  # the lid servo moves the lid load to the plate's reaction (saturated Janssen column) while
  # not measuring: K mu_eff is 0.30-0.31 at 2b = 16, not 0.35, and smaller at 2b = 44
  # (the lid K mu_eff column of studies/beta_width/checks.md)
  lid_servo: {gain: 1.0, balance_tol: 0.06, max_change: 0.5}
  gravity_scale: 1.0            # pressure-scaling check only (tradeoff point); keep 1
  precision: {beta_se: 0.0, u_se: 0.0}  # measure until these standard errors (0: off; presets: config/paper.yaml)
  overlap_max: 0.03             # accurate points stay <= 1.7%; dt = 0.05 (4.3%) is wrong:
                                #   the run stops when two consecutive samples exceed it ...
  overlap_spike_factor: 2.0     #   ... or one sample exceeds this x overlap_max
  ke_max: 1.0
  no_flow_flux: 0.3
  progress_seconds: 15

profile:
  kernel: gaussian
  kernel_width: 0.5
  bin_width: 1.0
  grid_spacing: 0.25
  box_width: 1.5                # the experiment's sliding box for C(y)
  fluct_cells: [1.5, 3.0, 6.0]
  allow_unsteady: false
  flux_tol: 0.02
  wall_exclusion: 2.0

fit:
  n_boot: 200
  bootstrap_seed: 0
  weighting: none                 # equal weights: the misfit dominates the noise, and weights from
                                  #   a run's own windows bias beta up with few windows (studies/margins/weighting.md)
  smooth_bins: 5
  seed_variance: data/seed_variance.nc  # the widths campaign's at the default's 2 x 2b margins (data/README.md): few-seed runs report the error it implies

model:
  calibration_width: 16
  calibration_tilt: 0
  phi_source: measured          # measured: the DEM's own wall friction angle (16-17 deg); config: phi_deg
                                # (18 = the paper's value, the variant)
  phi_deg: 18.0
  global_fit: false

ngf:                            # nonlocal granular fluidity, beside eq. 4
  phi_deg: 18.0
  stresses: measured            # measured (DEM profiles) or closed_form (eq. 3/8)
  grid_points: 801
  parameters: measured          # measured: A, mu_s from `rheology`; fit: at the calibration scene
  rheology: data/rheology.nc    # the material's mu_s and A (studies/rheology/README.md)

figures:
  dpi: 150
  snapshot_seed: 1
