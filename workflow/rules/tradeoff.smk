# Speed against accuracy (issue 7). Not part of `rule all`:
#   snakemake --cores 2 results/figures/fig_tradeoff.png
TRADEOFF_POINTS = [p["name"] for p in config.get("tradeoff", {}).get("points", [])]


rule tradeoff_point:
    """One study point: pack, simulate, profile and fit with its overrides, timed."""
    output:
        "results/tradeoff/points/{point}.nc",
    params:
        cfg=params_of("tradeoff", "physics", "pack", "simulate", "profile"),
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
        cfg=params_of("tradeoff"),
        code=code_version("tradeoff"),
    log:
        "results/logs/tradeoff/summary.log",
    benchmark:
        "results/benchmarks/tradeoff/summary.tsv"
    script:
        "../scripts/tradeoff_summary.py"
