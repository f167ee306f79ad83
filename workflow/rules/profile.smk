rule profile:
    """Coarse-grained u, C, stresses and stress fluctuations, all seeds of a scene."""
    input:
        runs=lambda wc: [f"results/runs/{s.id}.nc" for s in GROUPS[wc.group]],
    output:
        "results/profiles/{group}.nc",
    params:
        cfg=params_of("profile"),
        code=code_version("profile"),
    log:
        "results/logs/profile/{group}.log",
    benchmark:
        "results/benchmarks/profile/{group}.tsv"
    resources:
        runtime=20,
        mem_mb=4000,
    script:
        "../scripts/profile.py"
