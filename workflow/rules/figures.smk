# Each figure is its own rule reading only netCDF results, so restyling one reruns
# nothing else.  Captions for `snakemake --report` live in workflow/report/.
FIG = "results/figures/{name}"
SNAPSHOT_RUN = f"results/runs/{CALIBRATION}_s{config['figures']['snapshot_seed']}.nc"
BLOCKED = sorted(g for g, sc in GROUPS.items() if sc[0].variant == "blocked")
TILTED_EXAMPLE = max(TILT_GROUPS, key=lambda g: GROUPS[g][0].tilt_deg) if TILT_GROUPS else CALIBRATION

FIGURE_INPUTS = {
    "fig05_velocity": dict(profiles=[f"results/profiles/{g}.nc" for g in VERTICAL_FREE],
                           fits=[f"results/fits/{g}.nc" for g in VERTICAL_FREE]),
    "fig06_beta": dict(beta="results/fits/beta_vs_width.nc"),
    "fig07_concentration": dict(profiles=[f"results/profiles/{g}.nc" for g in VERTICAL_FREE]),
    "fig08_14_stress_theory": dict(profiles=sorted({f"results/profiles/{CALIBRATION}.nc",
                                                    f"results/profiles/{TILTED_EXAMPLE}.nc"}),
                                   params="results/model/params.nc"),
    "fig09_force_network": dict(run=SNAPSHOT_RUN),
    "fig10_stress_profiles": dict(profile=f"results/profiles/{CALIBRATION}.nc"),
    "fig11_model_widths": dict(predictions="results/model/predictions.nc"),
    "fig13_model_tilts": dict(predictions="results/model/predictions.nc"),
    "fig_fluctuations": dict(profile=f"results/profiles/{CALIBRATION}.nc",
                             params="results/model/params.nc"),
    "fig_ngf_compare": dict(predictions="results/model/predictions.nc",
                            ngf="results/model/ngf_predictions.nc"),
}
ALL_FIGURES = [f"results/figures/{n}.{ext}" for n in FIGURE_INPUTS for ext in ("png", "pdf")]
# Figures outside `rule all` (their inputs are separate studies).
FIGURE_INPUTS["fig_tradeoff"] = dict(summary="results/tradeoff/summary.nc")


def figure_rule(name):
    rule:
        name:
            name
        input:
            **FIGURE_INPUTS[name],
        output:
            png=report(f"results/figures/{name}.png", caption=f"../report/{name}.rst",
                       category="Figures"),
            pdf=f"results/figures/{name}.pdf",
        params:
            figure=name,
            cfg=params_of("figures"),
            code=code_version("figures"),
        log:
            f"results/logs/figures/{name}.log",
        benchmark:
            f"results/benchmarks/figures/{name}.tsv"
        script:
            "../scripts/figure.py"


for _name in FIGURE_INPUTS:
    figure_rule(_name)


rule claims:
    """The paper's claims against our values (results/summary.csv)."""
    input:
        beta="results/fits/beta_vs_width.nc",
        params="results/model/params.nc",
        predictions="results/model/predictions.nc",
        profiles=[f"results/profiles/{g}.nc" for g in GROUP_IDS],
        fits=[f"results/fits/{g}.nc" for g in GROUP_IDS],
        ngf="results/model/ngf_predictions.nc",
    output:
        report("results/summary.csv", caption="../report/claims.rst", category="Claims"),
    params:
        figure="claims",
        cfg=params_of("figures"),
        code=code_version("figures"),
    log:
        "results/logs/figures/claims.log",
    benchmark:
        "results/benchmarks/figures/claims.tsv"
    script:
        "../scripts/figure.py"
