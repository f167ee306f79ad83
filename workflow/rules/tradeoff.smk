# Speed against accuracy (issue 7). Not part of `rule all`:
#   snakemake --cores 2 results/figures/fig_tradeoff.png
# Helpers (point lookup, run sharing): common.smk.


rule tradeoff_run:
    """Pack and simulate one seed of a study point, timed (a guard's stop is recorded)."""
    output:
        "results/tradeoff/runs/{run}.nc",
    log:
        "results/logs/tradeoff/runs/{run}.log",
    benchmark:
        "results/benchmarks/tradeoff/runs/{run}.tsv"
    resources:
        # longest measured 27 min per seed (2b = 44 at dt 0.01, V 0.05), RSS 0.2 GB
        runtime=per_attempt(60),
        mem_mb=per_attempt(1000),
    params:
        cfg=tradeoff_run_params,
        code=code_version("tradeoff_run"),
    script:
        "../scripts/tradeoff_run.py"


rule tradeoff_point:
    """Coarse-grain and fit one study point's runs with its profile overrides."""
    input:
        tradeoff_point_runs,
    output:
        "results/tradeoff/points/{point}.nc",
    log:
        "results/logs/tradeoff/{point}.log",
    benchmark:
        "results/benchmarks/tradeoff/{point}.tsv"
    resources:
        # coarse-grains up to 4 seeds x 12 windows at once (profile-like memory)
        runtime=per_attempt(15),
        mem_mb=per_attempt(2000),
    params:
        cfg=tradeoff_point_params,
        code=code_version("tradeoff"),
    script:
        "../scripts/tradeoff_point.py"


rule tradeoff_summary:
    """Errors against the reference, cost, Pareto front."""
    input:
        [f"results/tradeoff/points/{p}.nc" for p in TRADEOFF_POINTS],
    output:
        "results/tradeoff/summary.nc",
    log:
        "results/logs/tradeoff/summary.log",
    benchmark:
        "results/benchmarks/tradeoff/summary.tsv"
    params:
        cfg={"tradeoff": {"reference": TRADEOFF["reference"]}},
        code=code_version("tradeoff"),
    script:
        "../scripts/tradeoff_summary.py"
