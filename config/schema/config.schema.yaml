$schema: "https://json-schema.org/draft/2020-12/schema"
title: chuteflow configuration
description: >
  Every key of config/config.yaml with its type, range and default. Unknown keys are
  refused (additionalProperties: false) so a typo never runs silently.
type: object
additionalProperties: false
required: [scenes, physics, pack, simulate, profile, fit, model, ngf, figures]
$defs:
  numerics:
    type: object
    additionalProperties: false
    properties:
      dt: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 0.01, description: "time step in sqrt(d/g)"}
      iterations: {type: integer, minimum: 1, maximum: 1000, default: 20, description: "pymunk solver iterations"}
      collision_slop: {type: number, minimum: 0, maximum: 0.1, default: 0.005, description: "overlap tolerated before correction (d)"}
      collision_bias: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.001, description: "fraction of overlap left after one time unit"}
    required: [dt, iterations, collision_slop, collision_bias]
properties:
  scenes:
    type: object
    additionalProperties: false
    required: [widths, seeds]
    properties:
      widths:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 4, maximum: 400}
        description: "vertical bin widths 2b in d; below 4 d (about 3 grains) no bulk exists"
      tilts:
        type: array
        default: []
        uniqueItems: true
        items: {type: number, minimum: 0, exclusiveMaximum: 90}
        description: "tilts theta from the vertical (deg), simulated at tilt_width"
      tilt_width: {type: number, minimum: 4, maximum: 400, default: 16}
      seeds:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
      column: {type: string, enum: [lid, full], default: lid}
      blocked_widths:
        type: array
        default: []
        uniqueItems: true
        items: {type: number, minimum: 4, maximum: 400}
  physics:
    type: object
    additionalProperties: false
    properties:
      grain_diameters:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
        default: [0.8, 1.2]
      fraction_small: {type: number, minimum: 0, maximum: 1, default: 0.5}
      friction_angle_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90, default: 19.5}
      wall_friction_angle_deg: {type: number, minimum: 0, exclusiveMaximum: 90, default: 19.5}
      plate_friction_angle_deg: {type: number, minimum: 0, exclusiveMaximum: 90, default: 19.5}
      restitution: {type: number, minimum: 0, maximum: 1, default: 0.0}
  pack:
    type: object
    additionalProperties: false
    properties:
      packed_fraction: {type: number, exclusiveMinimum: 0.3, maximum: 0.91, default: 0.82}
      loose_fraction: {type: number, exclusiveMinimum: 0.05, maximum: 0.5, default: 0.45}
      damping: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "velocity kept per time unit while the grains rain down (1: no damping)"}
      measure_height: {type: number, exclusiveMinimum: 0, default: 20}
      margin_min: {type: number, minimum: 0, default: 10}
      margin_widths: {type: number, minimum: 0, default: 1.0}
      margin_max: {type: number, exclusiveMinimum: 0, default: 1.0e+6,
                   description: "cap on the margin (d); the study shows where a cap costs no accuracy"}
      full_height: {type: number, exclusiveMinimum: 0, default: 480}
      check_interval: {type: number, exclusiveMinimum: 0, default: 0.5}
      max_settle_time: {type: number, exclusiveMinimum: 0, default: 400}
      ke_tol: {type: number, exclusiveMinimum: 0, default: 1.0e-7}
      calm_checks: {type: integer, minimum: 1, default: 3}
      overlap_max: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1}
      numerics: {$ref: "#/$defs/numerics", default: {dt: 0.01, iterations: 20, collision_slop: 0.005, collision_bias: 0.001}}
  simulate:
    type: object
    additionalProperties: false
    properties:
      plate_speed: {type: number, exclusiveMinimum: 0, maximum: 5, default: 0.05}
      numerics: {$ref: "#/$defs/numerics", default: {dt: 0.02, iterations: 20, collision_slop: 0.005, collision_bias: 0.001}}
      wide_numerics:
        type: object
        additionalProperties: false
        description: "numerics (and plate speed) overrides for bins with 2b >= min_width"
        required: [min_width]
        properties:
          min_width: {type: number, minimum: 4}
          dt: {type: number, exclusiveMinimum: 0, maximum: 0.1}
          iterations: {type: integer, minimum: 1, maximum: 1000}
          plate_speed: {type: number, exclusiveMinimum: 0, maximum: 10}
      sample_travel: {type: number, exclusiveMinimum: 0, default: 0.25}
      window_travel: {type: number, exclusiveMinimum: 0, default: 10.0}
      min_travel: {type: number, minimum: 0, default: 20.0}
      measure_windows: {type: integer, minimum: 1, default: 3}
      max_travel: {type: number, exclusiveMinimum: 0, default: 150.0}
      steady_flux_tol: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02}
      steady_profile_tol: {type: number, exclusiveMinimum: 0, default: 0.08}
      steady_loss_tol: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1, description: "a measured window whose flux is off eq. 1 by more than this withdraws steady state"}
      steady_bin_width: {type: number, exclusiveMinimum: 0, default: 1.0}
      jam_top_speed: {type: number, minimum: 0, maximum: 1, default: 0.1, description: "a column top moving slower than this fraction of the plate speed after min_travel counts towards a jam"}
      jam_windows: {type: integer, minimum: 1, default: 3, description: "that many consecutive slow windows: the column has arched and jammed; the run stops, flagged"}
      janssen_k_mu: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.35, description: "K tan(delta_eff) for the initial lid stress b cos(theta)/(K mu) (rho g d); the lid servo corrects it per scene"}
      lid_servo:
        type: object
        additionalProperties: false
        description: "brings the lid load to the column's saturated Janssen stress while not measuring (plate load = lid load); gain 0 keeps the janssen_k_mu load"
        default: {gain: 0.0, balance_tol: 0.05, max_change: 0.5}
        required: [gain, balance_tol]
        properties:
          gain: {type: number, minimum: 0, maximum: 1, description: "fraction of the plate-minus-lid load difference applied per window (1: fixed-point step; 0: servo off)"}
          balance_tol: {type: number, exclusiveMinimum: 0, maximum: 1, description: "steady state needs |plate load / lid load - 1| within this (window mean)"}
          max_change: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "largest relative change of the lid load per window"}
      gravity_scale: {type: number, exclusiveMinimum: 0, maximum: 100, default: 1.0, description: "multiplies gravity (and the lid load): every stress scales with it; with V ~ sqrt(g) the inertial number is unchanged, so u(y) must not move (pressure-scaling check, issue 13)"}
      overlap_max: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1}
      ke_max: {type: number, exclusiveMinimum: 0, default: 1.0}
      no_flow_flux: {type: number, minimum: 0, maximum: 1, default: 0.3}
      progress_seconds: {type: number, exclusiveMinimum: 0, default: 15}
  profile:
    type: object
    additionalProperties: false
    properties:
      kernel: {type: string, enum: [gaussian, lucy], default: gaussian}
      kernel_width: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.5}
      bin_width: {type: number, exclusiveMinimum: 0, default: 1.0}
      grid_spacing: {type: number, exclusiveMinimum: 0, default: 0.25}
      box_width: {type: number, exclusiveMinimum: 0, default: 1.5}
      fluct_cells:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0}
        default: [1.5, 3.0, 6.0]
      allow_unsteady: {type: boolean, default: false}
      flux_tol: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02}
      wall_exclusion: {type: number, minimum: 0, default: 2.0}
  fit:
    type: object
    additionalProperties: false
    properties:
      n_boot: {type: integer, minimum: 0, maximum: 100000, default: 200}
      bootstrap_seed: {type: integer, minimum: 0, default: 0}
  model:
    type: object
    additionalProperties: false
    properties:
      calibration_width: {type: number, minimum: 4, default: 16}
      calibration_tilt: {type: number, minimum: 0, exclusiveMaximum: 90, default: 0}
      phi_source: {type: string, enum: [config, measured], default: config}
      phi_deg: {type: number, minimum: 0, exclusiveMaximum: 90, default: 18.0}
      global_fit: {type: boolean, default: false}
  ngf:
    type: object
    additionalProperties: false
    properties:
      phi_deg: {type: number, minimum: 0, exclusiveMaximum: 90, default: 18.0}
      stresses: {type: string, enum: [closed_form, measured], default: closed_form}
      grid_points: {type: integer, minimum: 51, maximum: 100001, default: 801}
  tradeoff:
    type: object
    additionalProperties: false
    description: "speed-accuracy study points (not part of `rule all`; target results/figures/fig_tradeoff.png)"
    properties:
      reference: {type: string, default: reference}
      points:
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [name, width]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
            width: {type: number, minimum: 2}
            tilt_deg: {type: number, minimum: 0, exclusiveMaximum: 90, default: 0}
            seeds: {type: array, items: {type: integer, minimum: 0}, minItems: 1, default: [1],
                    description: "seeds run for this point; points with equal DEM settings share runs"}
            windows: {type: integer, minimum: 1,
                      description: "use only the first N measured windows of each seed (cost prorated by plate travel)"}
            column: {type: string, enum: [lid, full], default: lid}
            overrides: {type: object, default: {}}
  figures:
    type: object
    additionalProperties: false
    properties:
      dpi: {type: integer, minimum: 30, maximum: 1200, default: 150}
      snapshot_seed: {type: integer, minimum: 0, default: 1}
