# Shared helpers: the scene lists implied by the config, checked before any job runs, and
# every function the rules call (no function is defined between rule definitions).
from chuteflow import tradeoff as _tradeoff
from chuteflow.config import (
    check,
    groups,
    calibration_group,
    code_version,
    scene_group,
    simulate_runtime_minutes,
)
from chuteflow.scene import GROUP_PATTERN, PACKING_PATTERN, SCENE_PATTERN, Scene
from chuteflow.scene import scene_params

check(config)

GROUPS = groups(config)  # scene group -> scenes (one per seed)
GROUP_IDS = sorted(GROUPS)
VERTICAL_FREE = sorted(
    g for g, sc in GROUPS.items() if sc[0].tilt_deg == 0 and sc[0].variant == "free"
)
TILT_GROUPS = sorted(
    (
        g
        for g, sc in GROUPS.items()
        if sc[0].width == config["scenes"]["tilt_width"] and sc[0].variant == "free"
    ),
    key=lambda g: GROUPS[g][0].tilt_deg,
)
CALIBRATION = calibration_group(config)


# Small jobs (seconds to a minute each: fits, model, figures, claims) run on the host that
# runs Snakemake, never as cluster jobs; the DEM, coarse-graining and study runs are the
# cluster's (their `resources:` are in their rules).
localrules:
    all,
    fit_scene,
    beta_vs_width,
    model_fit,
    model_predict,
    dtau_laws,
    ngf_fit,
    ngf_predict,
    figure,
    claims,
    tradeoff_summary,


wildcard_constraints:
    scene=SCENE_PATTERN,
    group=GROUP_PATTERN,
    packing=PACKING_PATTERN,


def params_of(*sections):
    """Only the rule's own config sections, as plain values (predictable reruns)."""
    return {s: config[s] for s in sections}


def per_attempt(base):
    """A resource that grows with the attempt: a retried job asks for base x attempt."""
    return lambda wildcards, attempt: base * attempt


# --- simulate -------------------------------------------------------------------------
def simulate_params(wildcards):
    """This scene's simulate section (wide bins take `wide_numerics`, see
    chuteflow.simulate.scene_params) and the physics."""
    scene = Scene.parse(wildcards.scene)
    return {
        "simulate": scene_params(
            config["simulate"],
            scene.width,
            n_seeds=len(config["scenes"]["seeds"]),
            column=scene.column,
        ),
        "physics": config["physics"],
    }


def simulate_runtime(wildcards, attempt):
    """Minutes a cluster gives one DEM run: from its size (a full column is ~10x a lid
    scene), growing with the attempt."""
    scene = Scene.parse(wildcards.scene)
    sim = simulate_params(wildcards)["simulate"]
    return attempt * simulate_runtime_minutes(config, scene, sim)


# --- figures --------------------------------------------------------------------------
SNAPSHOT_RUN = f"results/runs/{CALIBRATION}_s{config['figures']['snapshot_seed']}.nc"
TILTED_EXAMPLE = (
    max(TILT_GROUPS, key=lambda g: GROUPS[g][0].tilt_deg)
    if TILT_GROUPS
    else CALIBRATION
)
FIGURE_INPUTS = {
    "fig05_velocity": dict(
        profiles=[f"results/profiles/{g}.nc" for g in VERTICAL_FREE],
        fits=[f"results/fits/{g}.nc" for g in VERTICAL_FREE],
    ),
    "fig06_beta": dict(
        beta="results/fits/beta_vs_width.nc",
        blocked=[f"results/fits/{g}.nc" for g in GROUP_IDS if g.endswith("_blocked")],
    ),
    "fig07_concentration": dict(
        profiles=[f"results/profiles/{g}.nc" for g in VERTICAL_FREE]
    ),
    "fig08_14_stress_theory": dict(
        profiles=sorted(
            {
                f"results/profiles/{CALIBRATION}.nc",
                f"results/profiles/{TILTED_EXAMPLE}.nc",
            }
        ),
        params="results/model/params.nc",
    ),
    "fig09_force_network": dict(run=SNAPSHOT_RUN),
    "fig10_stress_profiles": dict(profile=f"results/profiles/{CALIBRATION}.nc"),
    "fig11_model_widths": dict(predictions="results/model/predictions.nc"),
    "fig13_model_tilts": dict(predictions="results/model/predictions.nc"),
    "fig_fluctuations": dict(
        profile=f"results/profiles/{CALIBRATION}.nc", params="results/model/params.nc"
    ),
    "fig_ngf_compare": dict(
        predictions="results/model/predictions.nc",
        ngf="results/model/ngf_predictions.nc",
    ),
    "fig_dtau": dict(dtau="results/model/dtau_laws.nc"),
    "fig_yield": dict(profiles=[f"results/profiles/{g}.nc" for g in VERTICAL_FREE]),
    "fig_column": dict(profiles=[f"results/profiles/{g}.nc" for g in VERTICAL_FREE]),
}
ALL_FIGURES = [
    f"results/figures/{n}.{ext}" for n in FIGURE_INPUTS for ext in ("png", "pdf")
]
# Figures outside `rule all` (their inputs are separate studies).
FIGURE_INPUTS["fig_tradeoff"] = dict(summary="results/tradeoff/summary.nc")


def figure_inputs(wildcards):
    return FIGURE_INPUTS[wildcards.name]


# --- tradeoff study (issue 7) ---------------------------------------------------------
TRADEOFF = config.get("tradeoff", {"points": [], "reference": "reference"})
TRADEOFF_POINTS = [p["name"] for p in TRADEOFF["points"]]


def tradeoff_point(name):
    return _tradeoff.point_named(TRADEOFF["points"], name)


def tradeoff_run_params(wildcards):
    """Only what the DEM of this (point, seed) depends on: its scene, its DEM overrides and
    the physics/pack/simulate sections. Profile overrides and the other points are not
    passed, so an analysis-only point or a new point never reruns an existing run."""
    name, _ = _tradeoff.split_run_id(wildcards.run)
    point = tradeoff_point(name)
    point = {**point, "overrides": _tradeoff.dem_overrides(point)}
    point.pop("windows", None)
    point.pop("seeds", None)
    return {"tradeoff": {"points": [point]}, **params_of(*_tradeoff.DEM_SECTIONS)}


def tradeoff_point_params(wildcards):
    return {
        "tradeoff": {"points": [tradeoff_point(wildcards.point)]},
        **params_of("profile", "fit"),
    }


def tradeoff_point_runs(wildcards):
    return [
        f"results/tradeoff/runs/{_tradeoff.run_source(TRADEOFF['points'], wildcards.point, s)}.nc"
        for s in _tradeoff.point_seeds(tradeoff_point(wildcards.point))
    ]
