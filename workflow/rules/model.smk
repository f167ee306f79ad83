rule model_fit:
    """alpha, dtau of eq. 4 fitted at the calibration scene (or globally)."""
    input:
        calibration=f"results/profiles/{CALIBRATION}.nc",
        profiles=lambda wc: ([f"results/profiles/{g}.nc" for g in GROUP_IDS]
                             if config["model"]["global_fit"] else []),
    output:
        "results/model/params.nc",
    params:
        cfg=params_of("model"),
        code=code_version("model"),
    log:
        "results/logs/model/params.log",
    benchmark:
        "results/benchmarks/model/params.tsv"
    script:
        "../scripts/model_fit.py"


rule model_predict:
    """Predictions of every scene with the calibrated parameters; errors per scene."""
    input:
        params="results/model/params.nc",
        profiles=[f"results/profiles/{g}.nc" for g in GROUP_IDS],
    output:
        "results/model/predictions.nc",
    params:
        cfg=params_of("model"),
        code=code_version("model"),
    log:
        "results/logs/model/predictions.log",
    benchmark:
        "results/benchmarks/model/predictions.tsv"
    script:
        "../scripts/model_predict.py"
