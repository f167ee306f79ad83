$schema: "https://json-schema.org/draft/2020-12/schema"
title: chuteflow configuration
description: >
  Every key of the configuration with its type, range and meaning. The values of the full
  reproduction live in one place, config/config.yaml (a --configfile is merged over it, so
  it gives the default of every key); this schema carries no second copy of them, except
  the per-point defaults of tradeoff.points, which config.yaml cannot hold. Unknown keys are
  refused (additionalProperties: false) and missing ones are named (required), so a typo
  never runs silently. config/README.md is generated from this file
  (python -m chuteflow config-doc). Lengths are in mean grain diameters d (2.5 mm in the
  experiment), times in sqrt(d/g), speeds in sqrt(g d), angles in degrees.
type: object
additionalProperties: false
required: [scenes, physics, pack, simulate, profile, fit, model, ngf, figures]
$defs:
  numerics:
    type: object
    additionalProperties: false
    description: "pymunk integrator settings"
    properties:
      dt: {type: number, exclusiveMinimum: 0, maximum: 0.1,
           description: "time step in sqrt(d/g); the cost goes as 1/dt, and above ~0.02 (0.01 at 2b >= 40) overlaps pass the guard's limit"}
      iterations: {type: integer, minimum: 1, maximum: 1000,
                   description: "pymunk solver iterations per step; fewer are cheaper (10 saves 29%) but raise the overlap and the u(y) error"}
      collision_slop: {type: number, minimum: 0, maximum: 0.1,
                       description: "overlap (d) tolerated before pymunk corrects it; pymunk's default 0.1 would allow 10% of a grain"}
      collision_bias: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                       description: "fraction of an overlap left after one time unit (pymunk's correction speed); smaller corrects harder"}
      spatial_order: {type: boolean,
                      description: "create grain bodies row by row along the channel so that neighbours are near in memory (speed only: x1.3-1.4 at 5,000-19,000 grains with the hash; results equal within errors, not bitwise)"}
      spatial_hash_above: {type: [integer, "null"], minimum: 0,
                           description: "use Chipmunk's spatial hash (1.5 d cells) instead of its bounding-box tree for scenes with more grains than this; null: always the tree (the hash is slower below ~2,000 grains)"}
      threads: {type: integer, minimum: 1, maximum: 2,
                description: "Chipmunk's threaded solver for one run (2 uses a second core; helps a single large run on an idle node, not a reproduction that already runs one job per core)"}
      collision_persistence: {type: integer, minimum: 1, maximum: 10,
                              description: "steps a separated contact keeps its Chipmunk arbiter (Chipmunk's default 3); a contact re-forming within them reports an impulse it did not apply and may pull (a solver artifact), 1 drops separated contacts at once so that every band force budget closes exactly; packings keep 3 (unchanged)"}
    required: [dt, iterations, collision_slop, collision_bias, spatial_order, spatial_hash_above, threads]
properties:
  run_name:
    type: string
    pattern: "^[A-Za-z0-9_.-]*$"
    description: "the results root: results/ when empty, results/<run_name>/ otherwise, so that presets (draft, default, paper, widths) sit side by side instead of overwriting one another (PyPSA-Eur's run: name); not part of any rule's parameters, so renaming reruns nothing that exists under the new root"
  scenes:
    type: object
    additionalProperties: false
    description: "which scenes run: widths, tilts, seeds, column and rotation variant"
    required: [widths, tilts, tilt_width, seeds, column, blocked_widths]
    properties:
      widths:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 4, maximum: 400}
        description: "vertical bin widths 2b (d), paper Fig. 5-6; below 4 d (about 3 grains) no bulk exists; the cost grows faster than 2b (grains and pressure)"
      tilts:
        type: array
        uniqueItems: true
        items: {type: number, minimum: 0, exclusiveMaximum: 90}
        description: "tilts theta from the vertical (degree), simulated at tilt_width (paper Fig. 13); must stay below the flow limit 90 - wall friction angle"
      tilt_width: {type: number, minimum: 4, maximum: 400,
                   description: "bin width 2b (d) of the tilted scenes (the paper's 16 d)"}
      seeds:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
        description: "random seeds of the packings; every scene runs once per seed (more seeds: smaller seed part of the beta error, linear cost)"
      column: {type: string, enum: [lid, full, periodic],
               description: "lid: a short column under the saturated Janssen stress (cheap); full: the experiment's pack.full_height with a free surface (7.5x the cost at 2b = 44); periodic: the fully developed column, periodic along the flow, no plate, lid or ends (simulate.periodic; LAMMPS engine, vertical free bins only, no packing)"}
      blocked_widths:
        type: array
        uniqueItems: true
        items: {type: number, minimum: 4, maximum: 400}
        description: "widths (d) also run with grain rotation blocked (paper section IV, wall slip 0.8 in MD)"
      blocked_margin_widths:
        type: [number, "null"]
        minimum: 0
        description: "the rotation-blocked scenes' band-to-lid/plate margin in units of 2b, with packings of their own (w16_lid_m1_s1); null: pack.margin_widths. With rotation blocked the 2b = 16 column jams at 2 x 2b"
  physics:
    type: object
    additionalProperties: false
    description: "the grains and the walls (paper section II)"
    required: [grain_diameters, fraction_small, friction_angle_deg, wall_friction_angle_deg,
               plate_friction_angle_deg, restitution]
    properties:
      grain_diameters:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
        description: "[small, large] disk diameters (d): the experiment's 2 and 3 mm rods over d = 2.5 mm; the mixture prevents crystallisation"
      fraction_small: {type: number, minimum: 0, maximum: 1,
                       description: "fraction of small grains by number"}
      friction_angle_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90,
                           description: "grain-grain contact friction angle (degree); tan 19.5 deg for the aluminium rods"}
      wall_friction_angle_deg: {type: number, minimum: 0, exclusiveMaximum: 90,
                                description: "grain-wall-rod contact friction angle (degree); it also sets the flow limit of the tilts"}
      wall:
        type: object
        additionalProperties: false
        description: "the walls' geometry: rows of rods (diameter, centre spacing along the flow; touching when equal) or flat frictional walls; packings follow it"
        properties:
          kind: {type: string, enum: [rods, flat], description: "rods (the experiment's) or flat (a smooth frictional wall)"}
          rod_diameter: {type: number, exclusiveMinimum: 0, maximum: 10, description: "rod diameter (d)"}
          rod_spacing: {type: number, exclusiveMinimum: 0, maximum: 20, description: "distance between rod centres along the flow (d); at least rod_diameter, and the gap below the smallest grain"}
      plate_friction_angle_deg: {type: number, minimum: 0, exclusiveMaximum: 90,
                                 description: "grain-plate contact friction angle (degree)"}
      restitution: {type: number, minimum: 0, maximum: 1,
                    description: "coefficient of restitution of every contact (0: perfectly inelastic, quasi-static)"}
  pack:
    type: object
    additionalProperties: false
    description: "the settled random packing of each width (stage pack)"
    required: [packed_fraction, loose_fraction, damping, measure_height, margin_min,
               margin_widths, margin_max, full_height, check_interval, max_settle_time, ke_tol,
               calm_checks, overlap_max, numerics]
    properties:
      packed_fraction: {type: number, exclusiveMinimum: 0.3, maximum: 0.91,
                        description: "area fraction assumed when counting the grains of a column (the settled 2D random packing's)"}
      loose_fraction: {type: number, exclusiveMinimum: 0.05, maximum: 0.5,
                       description: "area fraction of the loose random deposition the grains settle from; higher settles faster, too high fails to place grains"}
      damping: {type: number, exclusiveMinimum: 0, maximum: 1,
                description: "velocity kept per time unit while the grains rain down (1: no damping); lower settles faster"}
      measure_height: {type: number, exclusiveMinimum: 0,
                       description: "height (d) of the measured band; taller: more grains per sample (less noise), more cost"}
      margin_min: {type: number, minimum: 0,
                   description: "smallest distance (d) from the measured band to the lid and to the plate"}
      margin_widths: {type: number, minimum: 0,
                      description: "band-to-lid/plate margin in units of 2b (margin = max(margin_min, margin_widths x 2b)); 2b fixes the momentum balance, b costs less but biases beta (trade study)"}
      margin_max: {type: number, exclusiveMinimum: 0,
                   description: "cap on that margin (d); 1e6 means no cap (the study shows where a cap costs no accuracy)"}
      full_height: {type: number, exclusiveMinimum: 0,
                    description: "column height (d) of column: full where full_janssen_lengths is null (the experiment's 480 d)"}
      full_janssen_lengths: {type: [number, "null"], exclusiveMinimum: 0,
                             description: "column: full is sized to this many Janssen lengths b/(K mu) above the band (4: saturated to 98%), the band at the lid scene's distance from the plate; null: full_height"}
      full_k_mu: {type: number, exclusiveMinimum: 0, maximum: 2,
                  description: "K tan(delta_eff) of the Janssen length that sizes a full column (0.27-0.28 measured by the lid servo at 2b = 28-44)"}
      check_interval: {type: number, exclusiveMinimum: 0,
                       description: "time (sqrt(d/g)) between checks that the packing has come to rest"}
      max_settle_time: {type: number, exclusiveMinimum: 0,
                        description: "time (sqrt(d/g)) after which a packing still moving is an error"}
      ke_tol: {type: number, exclusiveMinimum: 0,
               description: "kinetic energy per grain (rho_s g d^3) below which a check counts as at rest"}
      calm_checks: {type: integer, minimum: 1,
                    description: "consecutive calm checks that declare the packing settled"}
      overlap_max: {type: number, exclusiveMinimum: 0, maximum: 1,
                    description: "guard: largest contact overlap (fraction of a diameter) allowed while settling"}
      numerics: {$ref: "#/$defs/numerics", description: "integrator settings while settling"}
  simulate:
    type: object
    additionalProperties: false
    description: "the plate-driven DEM run of each scene (stage simulate)"
    required: [plate_speed, numerics, sample_travel, window_travel, min_travel, measure_windows,
               max_travel, steady_flux_tol, steady_profile_tol, steady_loss_tol, steady_bin_width,
               jam_top_speed, jam_windows, janssen_k_mu, lid_servo, precision, gravity_scale, overlap_max,
               overlap_spike_factor, ke_max, no_flow_flux, progress_seconds]
    properties:
      plate_speed: {type: number, exclusiveMinimum: 0, maximum: 5,
                    description: "plate speed V (sqrt(g d)); faster is cheaper but raises the inertial number (quasi-static up to ~0.2 at 2b = 16)"}
      numerics: {$ref: "#/$defs/numerics", description: "integrator settings of the run (pymunk engine)"}
      engine: {type: string, enum: [pymunk, lammps],
               description: "DEM engine of the runs: pymunk (rigid contacts, impulse solver; numerics, wide_numerics, full_numerics) or lammps (soft contacts, LAMMPS GRANULAR gran/hooke/history; simulate.lammps); packings are pymunk's either way"}
      lammps:
        type: object
        additionalProperties: false
        description: "the LAMMPS engine's contacts, time step and MPI ranks (used only with engine: lammps)"
        required: [kn, kt_ratio, restitution, dt]
        properties:
          kn: {type: number, exclusiveMinimum: 0,
               description: "normal contact stiffness (m g / d per d of overlap, 2D density 1); the mean overlap is about the contact force over kn: keep it well below overlap_max at the scene's lid stress (scale kn with b in wide bins)"}
          kt_ratio: {type: number, minimum: 0, maximum: 1,
                     description: "tangential over normal stiffness kt / kn (2/7: the usual choice for disks)"}
          restitution: {type: number, minimum: 0, maximum: 1,
                        description: "normal restitution of a head-on collision of two mean (d = 1) grains, which sets the constant damping gamma_n (gamma_t = gamma_n / 2); lighter pairs bounce more, heavier and grain-rod pairs less; 0: critically damped"}
          dt: {type: number, exclusiveMinimum: 0, maximum: 0.01,
               description: "time step (sqrt(d/g)); the run refuses one that resolves the contact of two small grains in fewer than 10 steps"}
          skin: {type: number, exclusiveMinimum: 0, maximum: 1,
                 description: "neighbour-list skin (d)"}
          ranks: {type: integer, minimum: 1,
                  description: "MPI ranks of one run (default 1: one serial process). Above 1 the Snakemake rule starts every run as an MPI job of that many ranks (that many threads; on SLURM --ntasks; started by resources.mpi, the mpich wheel's mpiexec) and LAMMPS cuts the box across the channel into that many slabs side by side, each spanning the whole column; needs mpi4py. The run file has the same variables and attributes as one rank's; its numbers are another realisation (forces summed in another order)"}
      periodic:
        type: object
        additionalProperties: false
        description: "the fully developed column (scenes.column: periodic; chuteflow.simulate.periodic): the flux is held by a constraint (the grains' mean velocity relative to the walls is V), the walls' normal load by a slow servo that makes their drag carry the column's weight; used only by periodic scenes"
        required: [length, min_length, settle_travel, servo_travel, servo_gain, servo_max_change, k_mu_start, drag_tolerance, fill_fraction, rod_density]
        properties:
          length: {type: [number, "null"], exclusiveMinimum: 0,
                   description: "the period L (d) along the flow, a whole number of rods; null: max(2b, min_length). Refused below 2b (the period would cut the arches spanning the channel)"}
          min_length: {type: number, minimum: 10,
                       description: "the shortest default period (d): the lid scene's band length, several correlation lengths of the velocity fluctuations along the flow; a period of 64 d gives the same widths at 2b = 16 (studies/periodic/length.md)"}
          settle_travel: {type: number, exclusiveMinimum: 0,
                          description: "wall travel (d) with the servo on before the measured windows (simulate.measure_windows of simulate.window_travel, the servo fixed)"}
          servo_travel: {type: number, exclusiveMinimum: 0,
                         description: "the servo's time scale: wall travel (d) between its updates, over which the drag is averaged"}
          servo_gain: {type: number, exclusiveMinimum: 0, maximum: 2,
                       description: "relative change of the walls' normal stress per unit of (1 - drag / weight) at an update"}
          servo_max_change: {type: number, exclusiveMinimum: 0, maximum: 1,
                             description: "largest relative change of the walls' normal stress at one update"}
          k_mu_start: {type: number, exclusiveMinimum: 0, maximum: 2,
                       description: "the walls' first normal stress is the column's weight / (2 L k_mu_start)"}
          drag_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1,
                           description: "the controls' stated tolerance: a run is steady when the drag over the weight, averaged over the measured windows, is within this of 1 (the walls carry the weight); otherwise it is flagged unsteady"}
          fill_fraction: {type: number, exclusiveMinimum: 0.5, maximum: 0.9,
                          description: "solid fraction the cell's grain count is sized for (2b x L at this fraction)"}
          rod_density: {type: number, exclusiveMinimum: 0,
                        description: "the rods' mass per area (the rod rows are free across the channel and pushed by the servo)"}
      lammps_wide:
        type: array
        description: "the LAMMPS engine's stiffer contacts in wider bins: each bin takes the tier of the largest min_width <= 2b over simulate.lammps (the overlaps are the stress over kn, and the band's stress grows with b; dt shrinks as kn^-1/2); used only with engine: lammps"
        items:
          type: object
          additionalProperties: false
          required: [min_width]
          properties:
            min_width: {type: number, minimum: 4, description: "bins at least this wide (2b, d) take this tier"}
            kn: {type: number, exclusiveMinimum: 0, description: "normal contact stiffness of this tier (m g / d per d of overlap)"}
            dt: {type: number, exclusiveMinimum: 0, maximum: 0.01, description: "time step of this tier (sqrt(d/g))"}
      wide_numerics:
        type: object
        additionalProperties: false
        description: "numerics overrides and the plate speed's scale for bins with 2b >= min_width (wide bins need a smaller dt and, at equal inertial number, a faster plate)"
        required: [min_width]
        properties:
          min_width: {type: number, minimum: 4, description: "bins at least this wide (2b, d) take these overrides"}
          dt: {type: number, exclusiveMinimum: 0, maximum: 0.1, description: "time step (sqrt(d/g)) in wide bins"}
          iterations: {type: integer, minimum: 1, maximum: 1000, description: "solver iterations in wide bins"}
          plate_speed_scale: {type: number, exclusiveMinimum: 0, maximum: 20, description: "wide bins run at plate_speed_scale x simulate.plate_speed (an overlay's plate speed reaches every width)"}
          plate_speed: {description: "removed: refused by the config check (use plate_speed_scale)"}
      full_numerics:
        type: object
        additionalProperties: false
        description: "numerics overrides for free-surface columns (column: full), over wide_numerics"
        properties:
          dt: {type: number, exclusiveMinimum: 0, maximum: 0.1, description: "time step (sqrt(d/g)) of a full column"}
          iterations: {type: integer, minimum: 1, maximum: 1000, description: "solver iterations of a full column"}
      sample_travel: {type: number, exclusiveMinimum: 0,
                      description: "plate travel (d) between samples of the grain records; smaller: more records, bigger files"}
      window_travel: {type: number, exclusiveMinimum: 0,
                      description: "plate travel (d) per measurement window; windows are the unit of steady-state tests and of the statistics"}
      min_travel: {type: number, minimum: 0,
                   description: "plate travel (d) before steady state can be declared (the paper's 5 cm = 20 d)"}
      measure_windows: {type: integer, minimum: 1,
                        description: "steady windows measured per run; more: smaller window part of the beta error, linear cost"}
      max_travel: {type: number, exclusiveMinimum: 0,
                   description: "plate travel (d) at which a run that never became steady stops, flagged unsteady"}
      steady_flux_tol: {type: number, exclusiveMinimum: 0, maximum: 1,
                        description: "a window is steady when the flux condition eq. 1 holds within this (relative)"}
      steady_profile_tol: {type: number, exclusiveMinimum: 0,
                           description: "... and its profile differs from the previous window's by at most this mean |du| (units of V)"}
      steady_loss_tol: {type: number, exclusiveMinimum: 0, maximum: 1,
                        description: "a measured window whose flux is off eq. 1 by more than this withdraws steady state"}
      steady_bin_width: {type: number, exclusiveMinimum: 0,
                         description: "bin width (d) of the per-window velocity profile of the steady-state test"}
      jam_top_speed: {type: number, minimum: 0, maximum: 1,
                      description: "a column top moving slower than this fraction of the plate speed after min_travel counts towards a jam"}
      jam_windows: {type: integer, minimum: 1,
                    description: "that many consecutive slow windows: the column has arched and jammed; the run stops, flagged"}
      janssen_k_mu: {type: number, exclusiveMinimum: 0, maximum: 10,
                     description: "K tan(delta_eff) for the initial lid stress b cos(theta)/(K mu) (rho g d); the lid servo corrects it per scene"}
      lid_servo:
        type: object
        additionalProperties: false
        description: "brings the lid load to the column's saturated Janssen stress while not measuring (plate load = lid load); gain 0 keeps the janssen_k_mu load"
        required: [gain, balance_tol, max_change]
        properties:
          gain: {type: number, minimum: 0, maximum: 1, description: "fraction of the plate-minus-lid load difference applied per window (1: fixed-point step; 0: servo off)"}
          balance_tol: {type: number, exclusiveMinimum: 0, maximum: 1, description: "steady state needs |plate load / lid load - 1| within this (window mean)"}
          max_change: {type: number, exclusiveMinimum: 0, maximum: 1, description: "largest relative change of the lid load per window"}
      precision:
        type: object
        additionalProperties: false
        description: "measure until a stated precision: every run keeps measuring windows (beyond measure_windows) until the combined standard errors of its scene would reach these, each of the n seeds to sqrt(n) x the target, capped by max_travel; 0 = off"
        required: [beta_se, u_se]
        properties:
          beta_se: {type: number, minimum: 0, maximum: 10, description: "target standard error of beta of a scene (d), all seeds combined; 0: no target"}
          u_se: {type: number, minimum: 0, maximum: 1, description: "target rms standard error of u(y) of a scene (units of the plate speed), all seeds combined; 0: no target"}
      gravity_scale: {type: number, exclusiveMinimum: 0, maximum: 100,
                      description: "multiplies gravity (and the lid load): every stress scales with it; with V ~ sqrt(g) the inertial number is unchanged, so u(y) must not move (pressure-scaling check: studies/beta_width/checks.md)"}
      overlap_max: {type: number, exclusiveMinimum: 0, maximum: 1,
                    description: "guard: largest contact overlap (fraction of a diameter); beyond it at two consecutive samples the run stops with an error naming scene and time"}
      overlap_spike_factor: {type: number, minimum: 1, maximum: 10,
                             description: "guard: one sample's largest overlap may reach this x overlap_max (a single collision the solver resolves within steps); beyond it the run stops at once"}
      ke_max: {type: number, exclusiveMinimum: 0,
               description: "guard: kinetic energy per grain (rho_s g d^3) that stops a run as a blow-up"}
      no_flow_flux: {type: number, minimum: 0, maximum: 1,
                     description: "guard: after min_travel, a column whose mean relative velocity stays below this has arched (no flow): the run stops"}
      progress_seconds: {type: number, exclusiveMinimum: 0,
                         description: "wall-clock seconds between progress lines in the run's log"}
  profile:
    type: object
    additionalProperties: false
    description: "coarse-graining of the runs into profiles across the bin (stage profile)"
    required: [kernel, kernel_width, bin_width, grid_spacing, box_width, fluct_cells,
               allow_unsteady, flux_tol, wall_exclusion]
    properties:
      kernel: {type: string, enum: [gaussian, lucy],
               description: "coarse-graining kernel in y for density, concentration and stresses"}
      kernel_width: {type: number, exclusiveMinimum: 0, maximum: 10,
                     description: "kernel width (d); wider is smoother and blurs the wall layers (0.25-1 leaves beta unchanged)"}
      bin_width: {type: number, exclusiveMinimum: 0,
                  description: "width (d) of the velocity bins of u(y), the experiment's binning; at most half the narrowest width"}
      grid_spacing: {type: number, exclusiveMinimum: 0,
                     description: "spacing (d) of the grid the kernel fields are evaluated on"}
      box_width: {type: number, exclusiveMinimum: 0,
                  description: "width (d) of the sliding box of the experiment's concentration C(y)"}
      fluct_cells:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0}
        description: "edges (d) of the square cells of the stress-fluctuation statistics (the fluctuation depends on the cell size)"
      allow_unsteady: {type: boolean,
                       description: "coarse-grain runs that never reached steady state (for inspection; flagged in the file)"}
      flux_tol: {type: number, exclusiveMinimum: 0, maximum: 1,
                 description: "the profile's flux_check passes when its mean flux is within this of 1 (eq. 1)"}
      wall_exclusion: {type: number, minimum: 0,
                       description: "distance (d) from the walls left out of the momentum-balance and sigma_y checks"}
  fit:
    type: object
    additionalProperties: false
    description: "the plug-plus-parabola fit of the velocity profiles (stage fit)"
    required: [n_boot, bootstrap_seed]
    properties:
      n_boot: {type: integer, minimum: 0, maximum: 100000,
               description: "bootstrap resamples for the beta intervals; the fit's cost is linear in it"}
      bootstrap_seed: {type: integer, minimum: 0,
                       description: "seed of the bootstrap's random numbers (reproducible intervals)"}
      weighting: {type: string, enum: [floored, pooled, window, none],
                  description: "errors the plug-parabola fit is weighted by: none = equal weights, ordinary least squares (default: the misfit dominates the noise, and weights from a run's own windows bias beta upward when the windows are few, studies/margins/weighting.md); floored = pooled noise (window variance folded about y = 0, smoothed over smooth_bins) plus the error floor that makes chi2/dof = 1; pooled = the pooled noise alone; window = each bin's own window scatter (follows the noise of its weights)"}
      smooth_bins: {type: integer, minimum: 1, maximum: 21,
                    description: "bins the pooled noise variance is averaged over (the weighted fits, and the equal-weight fit's chi2 record)"}
      seed_variance: {type: [string, "null"],
                      description: "a seed-level variance file (python -m chuteflow seed-variance; the widths campaign's is data/seed_variance.nc, data/README.md): runs of few seeds report the error it implies where it exceeds the bootstrap's; null: bootstrap (and, with >= 6 seeds, between-seed) errors only"}
  model:
    type: object
    additionalProperties: false
    description: "the stress-fluctuation model eq. 4 (stage model)"
    required: [calibration_width, calibration_tilt, phi_source, phi_deg, global_fit]
    properties:
      calibration_width: {type: number, minimum: 4,
                          description: "bin width 2b (d) of the scene alpha and dtau are fitted at (the paper's 16 d); must name a simulated scene"}
      calibration_tilt: {type: number, minimum: 0, exclusiveMaximum: 90,
                         description: "tilt (degree) of the calibration scene"}
      phi_source: {type: string, enum: [config, measured],
                   description: "internal friction angle of eq. 8: config takes phi_deg, measured the DEM's effective wall friction angle"}
      phi_deg: {type: number, minimum: 0, exclusiveMaximum: 90,
                description: "internal friction angle phi (degree) when phi_source is config (the paper's 18)"}
      global_fit: {type: boolean,
                   description: "fit alpha, dtau to every free scene at once instead of the calibration scene alone"}
  ngf:
    type: object
    additionalProperties: false
    description: "the nonlocal granular fluidity model beside eq. 4"
    required: [phi_deg, stresses, grid_points]
    properties:
      phi_deg: {type: number, minimum: 0, exclusiveMaximum: 90,
                description: "friction angle phi (degree) of the closed-form stresses"}
      stresses: {type: string, enum: [closed_form, measured],
                 description: "stresses the model is solved with: closed_form (eq. 3/8) or measured (the DEM profiles)"}
      grid_points: {type: integer, minimum: 51, maximum: 100001,
                    description: "grid points across the bin of the fluidity solver; more: accurate wall layers, linear cost"}
      parameters: {type: string, enum: [fit, measured],
                   description: "A and mu_s: measured on the material (the file ngf.rheology; nothing fitted to the chute but each scene's wall slip) or fit at the calibration scene"}
      rheology: {type: string,
                 description: "netCDF with the material's mu_s, A and their errors (studies/rheology/analyse.py writes it); read when parameters is measured"}
  tradeoff:
    type: object
    additionalProperties: false
    description: "speed-accuracy study points (not part of `rule all`; the study's own are studies/speed/tradeoff.yaml, an overlay; target results/figures/fig_tradeoff.png)"
    required: [reference, points]
    properties:
      reference: {type: string,
                  description: "name of the reference point; a point's errors are against `reference` or `reference_*` of its scene"}
      points:
        type: array
        description: "the study points: each is the default configuration with its overrides, for one scene"
        items:
          type: object
          additionalProperties: false
          required: [name, width]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9_.-]+$",
                   description: "point name (file names under results/tradeoff/)"}
            width: {type: number, minimum: 2, description: "bin width 2b (d) of the point's scene"}
            tilt_deg: {type: number, minimum: 0, exclusiveMaximum: 90, default: 0,
                       description: "tilt (degree) of the point's scene"}
            seeds: {type: array, items: {type: integer, minimum: 0}, minItems: 1, default: [1],
                    description: "seeds run for this point; points with equal DEM settings share runs"}
            windows: {type: integer, minimum: 1,
                      description: "use only the first N measured windows of each seed (cost prorated by plate travel)"}
            column: {type: string, enum: [lid, full], default: lid,
                     description: "column of the point's scene (as scenes.column)"}
            overrides: {type: object, default: {},
                        description: "dotted config keys and the values this point changes, e.g. simulate.numerics.dt: 0.01"}
  figures:
    type: object
    additionalProperties: false
    description: "the figures and the claims table (stage figures)"
    required: [dpi, snapshot_seed]
    properties:
      dpi: {type: integer, minimum: 30, maximum: 1200,
            description: "resolution of the PNG figures (the PDFs are vector)"}
      snapshot_seed: {type: integer, minimum: 0,
                      description: "seed whose run draws the force-network snapshot (Fig. 9); must be in scenes.seeds"}
