rule simulate:
    """Plate-driven DEM run of one scene until steady state plus the measured windows."""
    input:
        packing=lambda wc: f"{RESULTS}packings/{Scene.parse(wc.scene).packing_id}.nc",
    output:
        f"{RESULTS}runs/{{scene}}.nc",
    log:
        f"{RESULTS}logs/simulate/{{scene}}.log",
    benchmark:
        f"{RESULTS}benchmarks/simulate/{{scene}}.tsv"
    # Chipmunk's threaded solver (simulate.numerics.threads: 2) uses a second core
    threads: config["simulate"]["numerics"]["threads"]
    resources:
        # sized from the run's grains and steps (config.simulate_runtime_minutes): lid
        # scenes get the 30-min floor, a full column at 2b = 28-44 a few hours
        runtime=simulate_runtime,
        mem_mb=per_attempt(1000),
    params:
        cfg=simulate_params,
        code=simulate_code,
    script:
        "../scripts/simulate.py"
