# Speed against accuracy (issue 7). Not part of `rule all`:
#   snakemake --cores 2 results/figures/fig_tradeoff.png
TRADEOFF_POINTS = [p["name"] for p in config.get("tradeoff", {}).get("points", [])]


def tradeoff_point_params(wildcards):
    """Only this point's definition and the sections it overrides: adding a point to the
    study reruns that point alone."""
    point = next(p for p in config["tradeoff"]["points"] if p["name"] == wildcards.point)
    return {"tradeoff": {"points": [point]}, **params_of("physics", "pack", "simulate", "profile")}


rule tradeoff_point:
    """One study point: pack, simulate, profile and fit with its overrides, timed."""
    output:
        "results/tradeoff/points/{point}.nc",
    params:
        cfg=tradeoff_point_params,
        code=code_version("tradeoff"),
    log:
        "results/logs/tradeoff/{point}.log",
    benchmark:
        "results/benchmarks/tradeoff/{point}.tsv"
    resources:
        runtime=60,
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
        cfg={"tradeoff": {"reference": config["tradeoff"]["reference"]}},
        code=code_version("tradeoff"),
    log:
        "results/logs/tradeoff/summary.log",
    benchmark:
        "results/benchmarks/tradeoff/summary.tsv"
    script:
        "../scripts/tradeoff_summary.py"
