def simulate_params(scene):
    """This scene's simulate section (wide bins take `wide_numerics`, see
    chuteflow.simulate.scene_params) and the physics."""
    return {"simulate": scene_params(config["simulate"], scene.width), "physics": config["physics"]}


rule simulate:
    """Plate-driven DEM run of one scene until steady state plus the measured windows."""
    input:
        packing=lambda wc: f"results/packings/{Scene.parse(wc.scene).packing_id}.nc",
    output:
        "results/runs/{scene}.nc",
    params:
        cfg=lambda wc: simulate_params(Scene.parse(wc.scene)),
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
