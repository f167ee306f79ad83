rule pack:
    """Random deposition of one width's grains, settled under gravity (reused by every
    tilt and variant of the width)."""
    output:
        "results/packings/{packing}.nc",
    params:
        cfg=params_of("pack", "physics"),
        code=code_version("pack"),
    log:
        "results/logs/pack/{packing}.log",
    benchmark:
        "results/benchmarks/pack/{packing}.tsv"
    resources:
        runtime=20,
        mem_mb=1000,
    script:
        "../scripts/pack.py"
