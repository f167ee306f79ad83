rule pack:
    """Random deposition of one width's grains, settled under gravity (reused by every
    tilt and variant of the width)."""
    output:
        f"{RESULTS}packings/{{packing}}.nc",
    log:
        f"{RESULTS}logs/pack/{{packing}}.log",
    benchmark:
        f"{RESULTS}benchmarks/pack/{{packing}}.tsv"
    resources:
        # sized from the packing's grains and its settle limit (resources.pack_runtime_minutes):
        # 15 min (the floor) for small lid packings to ~2 h for a full column; RSS 0.11-0.17 GB
        runtime=pack_runtime,
        mem_mb=per_attempt(500),
    params:
        cfg=pack_rule_params,
        code=code_version("pack"),
    script:
        "../scripts/pack.py"
