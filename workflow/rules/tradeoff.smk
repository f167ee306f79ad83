# Speed against accuracy. Not part of `rule all`:
#   snakemake results/figures/fig_tradeoff.png --cores 2 --configfile studies/speed/tradeoff.yaml
# Helpers (point lookup, run sharing): common.smk.


rule tradeoff_run:
    """Pack and simulate one seed of a study point, timed (a guard's stop is recorded)."""
    output:
        f"{RESULTS}tradeoff/runs/{{run}}.nc",
    log:
        f"{RESULTS}logs/tradeoff/runs/{{run}}.log",
    benchmark:
        f"{RESULTS}benchmarks/tradeoff/runs/{{run}}.tsv"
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
        f"{RESULTS}tradeoff/points/{{point}}.nc",
    log:
        f"{RESULTS}logs/tradeoff/{{point}}.log",
    benchmark:
        f"{RESULTS}benchmarks/tradeoff/{{point}}.tsv"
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
        [f"{RESULTS}tradeoff/points/{p}.nc" for p in TRADEOFF_POINTS],
    output:
        f"{RESULTS}tradeoff/summary.nc",
    log:
        f"{RESULTS}logs/tradeoff/summary.log",
    benchmark:
        f"{RESULTS}benchmarks/tradeoff/summary.tsv"
    params:
        cfg={"tradeoff": {"reference": TRADEOFF["reference"]}},
        code=code_version("tradeoff"),
    script:
        "../scripts/tradeoff_summary.py"
