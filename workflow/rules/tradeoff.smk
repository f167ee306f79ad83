# Speed against accuracy (issue 7). Not part of `rule all`:
#   snakemake --cores 2 results/figures/fig_tradeoff.png
from chuteflow import tradeoff as _tradeoff

TRADEOFF = config.get("tradeoff", {"points": [], "reference": "reference"})
TRADEOFF_POINTS = [p["name"] for p in TRADEOFF["points"]]


def _tradeoff_point(name):
    return _tradeoff.point_named(TRADEOFF["points"], name)


def tradeoff_run_params(wildcards):
    """Only what the DEM of this (point, seed) depends on: its scene, its DEM overrides and
    the physics/pack/simulate sections. Profile overrides and the other points are not
    passed, so an analysis-only point or a new point never reruns an existing run."""
    name, _ = _tradeoff.split_run_id(wildcards.run)
    point = _tradeoff_point(name)
    point = {**point, "overrides": _tradeoff.dem_overrides(point)}
    point.pop("windows", None)
    point.pop("seeds", None)
    return {"tradeoff": {"points": [point]}, **params_of(*_tradeoff.DEM_SECTIONS)}


def tradeoff_point_runs(wildcards):
    return [f"results/tradeoff/runs/{_tradeoff.run_source(TRADEOFF['points'], wildcards.point, s)}.nc"
            for s in _tradeoff.point_seeds(_tradeoff_point(wildcards.point))]


rule tradeoff_run:
    """Pack and simulate one seed of a study point, timed (a guard's stop is recorded)."""
    output:
        "results/tradeoff/runs/{run}.nc",
    params:
        cfg=tradeoff_run_params,
        code=code_version("tradeoff_run"),
    log:
        "results/logs/tradeoff/runs/{run}.log",
    benchmark:
        "results/benchmarks/tradeoff/runs/{run}.tsv"
    resources:
        runtime=120,
        mem_mb=3000,
    script:
        "../scripts/tradeoff_run.py"


rule tradeoff_point:
    """Coarse-grain and fit one study point's runs with its profile overrides."""
    input:
        tradeoff_point_runs,
    output:
        "results/tradeoff/points/{point}.nc",
    params:
        cfg=lambda wc: {"tradeoff": {"points": [_tradeoff_point(wc.point)]},
                        **params_of("profile", "fit")},
        code=code_version("tradeoff"),
    log:
        "results/logs/tradeoff/{point}.log",
    benchmark:
        "results/benchmarks/tradeoff/{point}.tsv"
    resources:
        runtime=30,
        mem_mb=3000,
    script:
        "../scripts/tradeoff_point.py"


rule tradeoff_summary:
    """Errors against the reference, cost, Pareto front."""
    input:
        [f"results/tradeoff/points/{p}.nc" for p in TRADEOFF_POINTS],
    output:
        "results/tradeoff/summary.nc",
    params:
        cfg={"tradeoff": {"reference": TRADEOFF["reference"]}},
        code=code_version("tradeoff"),
    log:
        "results/logs/tradeoff/summary.log",
    benchmark:
        "results/benchmarks/tradeoff/summary.tsv"
    script:
        "../scripts/tradeoff_summary.py"
