rule fit_scene:
    """Plug-plus-parabola fit (section III): beta, U_inf, U_s per wall, bootstrap CI."""
    input:
        profile="results/profiles/{group}.nc",
        # a seed-level variance study (fit.seed_variance): errors of few-seed runs
        seed_variance=config["fit"]["seed_variance"] or [],
    output:
        "results/fits/{group}.nc",
    log:
        "results/logs/fit/{group}.log",
    benchmark:
        "results/benchmarks/fit/{group}.tsv"
    params:
        cfg=params_of("fit"),
        code=code_version("fit"),
    script:
        "../scripts/fit_scene.py"


rule beta_vs_width:
    """Shear-zone thickness against bin width (paper Fig. 6)."""
    input:
        [f"results/fits/{g}.nc" for g in VERTICAL_FREE],
    output:
        "results/fits/beta_vs_width.nc",
    log:
        "results/logs/fit/beta_vs_width.log",
    benchmark:
        "results/benchmarks/fit/beta_vs_width.tsv"
    params:
        cfg=params_of("fit"),
        code=code_version("fit"),
    script:
        "../scripts/beta_vs_width.py"
