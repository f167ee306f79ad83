# The speed-accuracy trade study's points (README: presets; studies/speed/): an overlay on
# config/config.yaml that holds only the study's points, each the default configuration with
# its overrides for one scene.
#   snakemake results/figures/fig_tradeoff.png --cores 2 --configfile studies/speed/tradeoff.yaml
tradeoff:                       # speed against accuracy: snakemake results/figures/fig_tradeoff.png
  reference: reference          # errors of each point against `reference` or `reference_*` of its scene
  points:
    # 2b = 16, numerics reference: dt 0.005, 40 iterations, plate 0.025 (2 seeds, 3 windows each)
    - {name: reference, width: 16, seeds: [1, 2], overrides: {simulate.numerics.dt: 0.005, simulate.numerics.iterations: 40, simulate.plate_speed: 0.025}}
    # statistics at the default numerics: 4 seeds x 12 measured windows; the points below
    # that share these overrides analyse the same runs (plate travel and seeds used)
    - {name: long, width: 16, seeds: [1, 2, 3, 4], overrides: &long {simulate.measure_windows: 12, simulate.max_travel: 250}}
    - {name: default, width: 16, seeds: [1, 2], windows: 3, overrides: *long}   # = production
    - {name: seeds_1, width: 16, seeds: [1], windows: 3, overrides: *long}
    - {name: seeds_4, width: 16, seeds: [1, 2, 3, 4], windows: 3, overrides: *long}
    - {name: windows_1, width: 16, seeds: [1, 2, 3, 4], windows: 1, overrides: *long}
    - {name: windows_6, width: 16, seeds: [1, 2, 3, 4], windows: 6, overrides: *long}
    - {name: kernel_1.0, width: 16, seeds: [1, 2], windows: 3, overrides: {simulate.measure_windows: 12, simulate.max_travel: 250, profile.kernel_width: 1.0}}
    - {name: kernel_0.25, width: 16, seeds: [1, 2], windows: 3, overrides: {simulate.measure_windows: 12, simulate.max_travel: 250, profile.kernel_width: 0.25}}
    # numerics, one knob at a time (2 seeds, 3 windows)
    - {name: dt_0.01, width: 16, seeds: [1, 2], overrides: {simulate.numerics.dt: 0.01}}
    - {name: iter_10, width: 16, seeds: [1, 2], overrides: {simulate.numerics.iterations: 10}}
    - {name: iter_40, width: 16, seeds: [1], overrides: {simulate.numerics.iterations: 40}}
    - {name: slop_0.02, width: 16, seeds: [1, 2], overrides: {simulate.numerics.collision_slop: 0.02}}
    - {name: V_0.025, width: 16, seeds: [1], overrides: {simulate.plate_speed: 0.025}}
    - {name: V_0.1, width: 16, seeds: [1, 2], overrides: {simulate.plate_speed: 0.1}}
    - {name: V_0.2, width: 16, seeds: [1, 2], overrides: {simulate.plate_speed: 0.2}}
    - {name: margins_b, width: 16, seeds: [1, 2], overrides: {pack.margin_widths: 0.5}}
    # column: a tall free-surface column (no lid; Janssen-saturated by its own weight)
    - {name: tall_free_surface, width: 16, seeds: [1, 2], column: full, overrides: {pack.full_height: 160, pack.full_janssen_lengths: null}}
    # stability at the extremes: each must be stopped by a guard or flagged
    - {name: extreme_dt_0.05, width: 16, overrides: {simulate.numerics.dt: 0.05, simulate.overlap_max: 0.1}}
    - {name: extreme_iter_2, width: 16, overrides: {simulate.numerics.iterations: 2}}
    - {name: extreme_V_1.0, width: 16, overrides: {simulate.plate_speed: 1.0}}
    - {name: extreme_tilt_68, width: 16, tilt_deg: 68}
    - {name: extreme_width_4, width: 4}
    # 2b = 44, the widest bin: reference = dt 0.01 (2 seeds, 3 windows; 27 min per seed)
    - {name: reference_w44, width: 44, seeds: [1, 2], overrides: {simulate.numerics.dt: 0.01}}
    - {name: dt_0.02_w44, width: 44, seeds: [2], overrides: {simulate.numerics.dt: 0.02, simulate.measure_windows: 6}}
    # same inertial number as 2b = 16 at V = 0.05 needs a faster plate (P grows with b)
    - {name: V_0.1_w44, width: 44, seeds: [1, 2, 3], overrides: {simulate.numerics.dt: 0.01, simulate.plate_speed: 0.1}}
    - {name: margins_b_w44, width: 44, seeds: [1, 2], overrides: {simulate.numerics.dt: 0.02, pack.margin_widths: 0.5}}
    # --- beta(2b) against solver, lid, fit and noise (lid servo on; studies/beta_width/) ---
    # 2b = 44 at the production numerics (dt 0.01, 20 iterations, V 0.1), seeds 3 and 4: with
    # the production runs (seeds 1, 2) four seeds at 20 iterations
    - {name: default_w44, width: 44, seeds: [3, 4]}
    # solver convergence at 2b = 44: iterations and dt one at a time
    - {name: iter_40_w44, width: 44, seeds: [1, 2], overrides: {simulate.numerics.iterations: 40}}
    - {name: iter_80_w44, width: 44, seeds: [1, 2], overrides: {simulate.numerics.iterations: 80}}
    - {name: dt_0.005_w44, width: 44, seeds: [1, 2], overrides: {simulate.numerics.dt: 0.005}}
    # pressure scaling: 2b = 16 at the stress level of 2b = 44 (gravity x 2.75, V x sqrt(2.75):
    # same inertial number) against 2b = 16 at the same dt; rigid grains: same beta
    - {name: pressure_ref_w16, width: 16, seeds: [1, 2, 3, 4], overrides: {simulate.numerics.dt: 0.01, simulate.measure_windows: 6}}
    - {name: pressure_x2.75_w16, width: 16, seeds: [1, 2, 3, 4], overrides: {simulate.numerics.dt: 0.01, simulate.measure_windows: 6, simulate.gravity_scale: 2.75, simulate.plate_speed: 0.0829}}
    # margins: 3b against 2b (the default before 2 x 2b; studies/margins has 2 x 2b against 2b)
    - {name: margins_3b_w16, width: 16, seeds: [1, 2], overrides: {pack.margin_widths: 1.5}}
    - {name: margins_3b_w44, width: 44, seeds: [1, 2], overrides: {pack.margin_widths: 1.5}}
