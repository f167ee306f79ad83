rule model_fit:
    """alpha, dtau of eq. 4 fitted at the calibration scene (or globally)."""
    input:
        calibration=f"{RESULTS}profiles/{CALIBRATION}.nc",
        profiles=lambda wc: (
            [f"{RESULTS}profiles/{g}.nc" for g in GROUP_IDS]
            if config["model"]["global_fit"]
            else []
        ),
    output:
        f"{RESULTS}model/params.nc",
    log:
        f"{RESULTS}logs/model/params.log",
    benchmark:
        f"{RESULTS}benchmarks/model/params.tsv"
    params:
        cfg=params_of("model"),
        code=code_version("model"),
    script:
        "../scripts/model_fit.py"


rule model_predict:
    """Predictions of every scene with the calibrated parameters; errors per scene."""
    input:
        params=f"{RESULTS}model/params.nc",
        profiles=[f"{RESULTS}profiles/{g}.nc" for g in GROUP_IDS],
    output:
        f"{RESULTS}model/predictions.nc",
    log:
        f"{RESULTS}logs/model/predictions.log",
    benchmark:
        f"{RESULTS}benchmarks/model/predictions.tsv"
    params:
        cfg=params_of("model"),
        code=code_version("model"),
    script:
        "../scripts/model_predict.py"


rule dtau_laws:
    """dtau per scene and dtau = const against dtau proportional to the mean stress."""
    input:
        profiles=[f"{RESULTS}profiles/{g}.nc" for g in GROUP_IDS],
    output:
        f"{RESULTS}model/dtau_laws.nc",
    log:
        f"{RESULTS}logs/model/dtau_laws.log",
    benchmark:
        f"{RESULTS}benchmarks/model/dtau_laws.tsv"
    params:
        cfg=params_of("model"),
        code=code_version("model"),
    script:
        "../scripts/dtau_laws.py"


rule ngf_fit:
    """Nonlocal granular fluidity: A, mu_s measured on the material, or fitted."""
    input:
        calibration=f"{RESULTS}profiles/{CALIBRATION}.nc",
        rheology=ngf_rheology_input(config),
    output:
        f"{RESULTS}model/ngf_params.nc",
    log:
        f"{RESULTS}logs/model/ngf_params.log",
    benchmark:
        f"{RESULTS}benchmarks/model/ngf_params.tsv"
    params:
        cfg=params_of("ngf"),
        code=code_version("ngf"),
    script:
        "../scripts/ngf_fit.py"


rule ngf_predict:
    """NGF predictions of every scene, errors side by side with the Eyring model's."""
    input:
        params=f"{RESULTS}model/ngf_params.nc",
        eyring=f"{RESULTS}model/predictions.nc",
        profiles=[f"{RESULTS}profiles/{g}.nc" for g in GROUP_IDS],
    output:
        f"{RESULTS}model/ngf_predictions.nc",
    log:
        f"{RESULTS}logs/model/ngf_predictions.log",
    benchmark:
        f"{RESULTS}benchmarks/model/ngf_predictions.tsv"
    params:
        cfg=params_of("ngf"),
        code=code_version("ngf"),
    script:
        "../scripts/ngf_predict.py"
