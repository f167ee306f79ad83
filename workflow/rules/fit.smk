rule fit_scene:
    """Plug-plus-parabola fit (section III): beta, U_inf, U_s per wall, bootstrap CI."""
    input:
        profile=f"{RESULTS}profiles/{{group}}.nc",
        # a seed-level variance study (fit.seed_variance): errors of few-seed runs
        seed_variance=config["fit"]["seed_variance"] or [],
    output:
        f"{RESULTS}fits/{{group}}.nc",
    log:
        f"{RESULTS}logs/fit/{{group}}.log",
    benchmark:
        f"{RESULTS}benchmarks/fit/{{group}}.tsv"
    params:
        cfg=params_of("fit"),
        code=code_version("fit"),
    script:
        "../scripts/fit_scene.py"


rule beta_vs_width:
    """Shear-zone thickness against bin width (paper Fig. 6)."""
    input:
        [f"{RESULTS}fits/{g}.nc" for g in VERTICAL_FREE],
    output:
        f"{RESULTS}fits/beta_vs_width.nc",
    log:
        f"{RESULTS}logs/fit/beta_vs_width.log",
    benchmark:
        f"{RESULTS}benchmarks/fit/beta_vs_width.tsv"
    params:
        cfg=params_of("fit"),
        code=code_version("fit"),
    script:
        "../scripts/beta_vs_width.py"
