rule profile:
    """Coarse-grained u, C, stresses and stress fluctuations, all seeds of a scene."""
    input:
        runs=lambda wc: [f"results/runs/{s.id}.nc" for s in GROUPS[wc.group]],
    output:
        "results/profiles/{group}.nc",
    log:
        "results/logs/profile/{group}.log",
    benchmark:
        "results/benchmarks/profile/{group}.tsv"
    resources:
        # under a minute per group; largest RSS 0.8 GB (2b = 44, README)
        runtime=per_attempt(10),
        mem_mb=per_attempt(2000),
    params:
        cfg=params_of("profile"),
        code=code_version("profile"),
    script:
        "../scripts/profile.py"
