rule profile:
    """Coarse-grained u, C, stresses and stress fluctuations, all seeds of a scene."""
    input:
        runs=lambda wc: [
            f"{RESULTS}runs/{s.id}.nc" for s in group_scenes(GROUPS, wc.group, config)
        ],
    output:
        f"{RESULTS}profiles/{{group}}.nc",
    log:
        f"{RESULTS}logs/profile/{{group}}.log",
    benchmark:
        f"{RESULTS}benchmarks/profile/{{group}}.tsv"
    resources:
        # under a minute per group; largest RSS 0.8 GB (2b = 44, README)
        runtime=per_attempt(10),
        mem_mb=per_attempt(2000),
    params:
        cfg=params_of("profile"),
        code=code_version("profile"),
    script:
        "../scripts/profile.py"
