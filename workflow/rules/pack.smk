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
        # longest measured 3.3 min (2b = 44), RSS 0.11 GB
        runtime=per_attempt(15),
        mem_mb=per_attempt(500),
    params:
        cfg=pack_rule_params,
        code=code_version("pack"),
    script:
        "../scripts/pack.py"
