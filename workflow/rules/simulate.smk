def simulate_params(scene):
    """This scene's simulate section: wide bins take `wide_numerics` (smaller dt, deeper
    columns press harder); the key itself is not passed, so a change to it reruns only
    the scenes it applies to."""
    sim = {k: v for k, v in config["simulate"].items() if k != "wide_numerics"}
    wide = config["simulate"].get("wide_numerics")
    if wide and scene.width >= wide["min_width"]:
        sim["numerics"] = {**sim["numerics"], **{k: v for k, v in wide.items() if k != "min_width"}}
    return {"simulate": sim, "physics": config["physics"]}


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
