rule simulate:
    """Plate-driven DEM run of one scene until steady state plus the measured windows."""
    input:
        packing=lambda wc: f"results/packings/{Scene.parse(wc.scene).packing_id}.nc",
    output:
        "results/runs/{scene}.nc",
    params:
        cfg=params_of("simulate", "physics"),
        code=code_version("simulate"),
    log:
        "results/logs/simulate/{scene}.log",
    benchmark:
        "results/benchmarks/simulate/{scene}.tsv"
    resources:
        runtime=60,
        mem_mb=3000,
    script:
        "../scripts/simulate.py"
