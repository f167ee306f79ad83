rule simulate:
    """Plate-driven DEM run of one scene until steady state plus the measured windows."""
    input:
        packing=lambda wc: f"results/packings/{Scene.parse(wc.scene).packing_id}.nc",
    output:
        "results/runs/{scene}.nc",
    log:
        "results/logs/simulate/{scene}.log",
    benchmark:
        "results/benchmarks/simulate/{scene}.tsv"
    # Chipmunk's threaded solver (simulate.numerics.threads: 2) uses a second core
    threads: config["simulate"]["numerics"]["threads"]
    resources:
        # longest production run 12 min (2b = 44), largest RSS 0.2 GB (README, Benchmarks)
        runtime=per_attempt(30),
        mem_mb=per_attempt(1000),
    params:
        cfg=simulate_params,
        code=code_version("simulate"),
    script:
        "../scripts/simulate.py"
