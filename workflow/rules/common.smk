# Shared helpers: the scene lists implied by the config, checked before any job runs, and
# every function the rules call (no function is defined between rule definitions).
from pathlib import Path

from chuteflow.figures import registry as _figure_registry
from chuteflow.tradeoff import points as _tradeoff
from chuteflow.core.config import (
    check,
    groups,
    calibration_group,
    code_version,
    group_scenes,
    key_sorted,
    lammps_ranks,
    ngf_rheology_input,
    pack_params,
    results_root,
    scene_group,
)
from chuteflow.pipeline.resources import (
    mpi_launcher,
    pack_runtime_minutes,
    simulate_runtime_minutes,
)
from chuteflow.core.scene import (
    ENDED_SCENE_PATTERN,
    GROUP_PATTERN,
    PACKING_PATTERN,
    PERIODIC_SCENE_PATTERN,
    SCENE_PATTERN,
    Scene,
)
from chuteflow.core.scene import packing_id, scene_params

# one key order whatever order the config files list them in (key_sorted)
_canonical = key_sorted(config)
config.clear()
config.update(_canonical)
check(config)
RESULTS = results_root(config)  # results/ or results/<run_name>/

GROUPS = groups(config)  # scene group -> scenes (one per seed)
GROUP_IDS = sorted(GROUPS)
CALIBRATION = calibration_group(config)
# the named sets of groups (vertical free bins, tilts, ...) the figures and fits select from
SCENE_SETS = _figure_registry.config_scene_sets(config)
VERTICAL_FREE = SCENE_SETS["vertical_free"]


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
    tables,
    tradeoff_summary,
    reanalyse_study,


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


# --- pack -----------------------------------------------------------------------------
def pack_runtime(wildcards, attempt):
    """The packing's cluster runtime (minutes), growing with the attempt."""
    return attempt * pack_runtime_minutes(config, wildcards.packing)


def pack_rule_params(wildcards):
    """The pack and physics sections of this packing (its own margin where it has one)."""
    return pack_params(wildcards.packing, config)


# --- simulate -------------------------------------------------------------------------
def simulate_code(wildcards):
    """The simulate stage's code version for this scene's engine (a periodic scene's: the
    periodic column's modules)."""
    stage = (
        "simulate_periodic"
        if Scene.parse(wildcards.scene).column == "periodic"
        else "simulate"
    )
    return code_version(
        stage, simulate_params(wildcards)["simulate"].get("engine", "pymunk")
    )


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


def simulate_packing(wildcards):
    """The packing this scene starts from (its own where it has its own margins)."""
    return f"{RESULTS}packings/{packing_id(Scene.parse(wildcards.scene), config['scenes'])}.nc"


def simulate_ranks(wildcards):
    """MPI ranks of this scene's run (simulate.lammps.ranks for the LAMMPS engine, else 1)."""
    return lammps_ranks(simulate_params(wildcards)["simulate"])


def simulate_threads(wildcards):
    """Cores of one run: its MPI ranks, or the pymunk solver's threads."""
    ranks = simulate_ranks(wildcards)
    return ranks if ranks > 1 else config["simulate"]["numerics"]["threads"]


def simulate_mem_mb(wildcards, attempt):
    return attempt * 1000 * simulate_ranks(wildcards)


def simulate_tasks(wildcards):
    ranks = simulate_ranks(wildcards)
    return ranks if ranks > 1 else None  # None: no such resource


def simulate_mpi(wildcards):
    return mpi_launcher() if simulate_ranks(wildcards) > 1 else None


def simulate_cpus_per_task(wildcards):
    return 1 if simulate_ranks(wildcards) > 1 else None


# A run on several ranks starts them from its script (simulate_mpi.py); every other run is
# the one in-process script, unchanged (an edited script would rerun every run).  The ranks
# are one config value for all scenes, so one script serves the whole workflow.
SIMULATE_SCRIPT = (
    "../scripts/simulate_mpi.py"
    if lammps_ranks(config["simulate"]) > 1
    else "../scripts/simulate.py"
)


def simulate_runtime(wildcards, attempt):
    """Minutes a cluster gives one DEM run: from its size (a full column is ~10x a lid
    scene), growing with the attempt."""
    scene = Scene.parse(wildcards.scene)
    sim = simulate_params(wildcards)["simulate"]
    return attempt * simulate_runtime_minutes(config, scene, sim)


# --- figures --------------------------------------------------------------------------
# The list of figures and their inputs: chuteflow.figures.registry.
FIGURE_INPUTS = {
    f.name: _figure_registry.resolve(f.inputs, SCENE_SETS, RESULTS.rstrip("/"))
    for f in _figure_registry.FIGURES
}
ALL_FIGURES = [
    f"{RESULTS}figures/{f.name}.{ext}"
    for f in _figure_registry.FIGURES
    if f.in_all
    for ext in ("png", "pdf")
]
CLAIMS_INPUTS = _figure_registry.resolve(
    _figure_registry.CLAIMS_INPUTS, SCENE_SETS, RESULTS.rstrip("/")
)


def figure_inputs(wildcards):
    return FIGURE_INPUTS[wildcards.name]


# --- tradeoff study: speed against accuracy (rules: tradeoff.smk) ----------------------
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
        f"{RESULTS}tradeoff/runs/{_tradeoff.run_source(TRADEOFF['points'], wildcards.point, s)}.nc"
        for s in _tradeoff.point_seeds(tradeoff_point(wildcards.point))
    ]


# --- studies ----------------------------------------------------------------------------
# A committed study folder with a study.yaml (the configs its runs used) can be reanalysed
# by the current code: studies/<study>/post/ (workflow/rules/studies.smk); a study may sit
# one level down (studies/lammps/preset: <study> is then lammps/preset).
STUDIES = sorted(
    p.parent.relative_to("studies").as_posix()
    for pattern in ("*/study.yaml", "*/*/study.yaml")
    for p in Path("studies").glob(pattern)
)


def study_inputs(wildcards):
    """A study's manifest, its committed profiles and fits, and the material's measured
    parameters the NGF stage reads (a new measurement reruns the reanalysis)."""
    d = Path("studies") / wildcards.study
    return {
        "manifest": str(d / "study.yaml"),
        "profiles": sorted(str(p) for p in (d / "profiles").glob("*.nc")),
        "fits": sorted(str(p) for p in (d / "fits").glob("*.nc")),
        "rheology": ngf_rheology_input(config),
    }


def study_manifest(wildcards):
    """A study's study.yaml: the config files its runs used, in --configfile order, and the
    commit they ran at (its configs are read as they were then)."""
    import yaml

    d = Path("studies") / wildcards.study
    m = yaml.safe_load((d / "study.yaml").read_text()) or {}
    if not m.get("configfiles"):
        raise ValueError(
            f"{d / 'study.yaml'}: expected `configfiles: [config/config.yaml, ...]`"
        )
    return {"configfiles": m["configfiles"], "commit": m.get("commit")}
