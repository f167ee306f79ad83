# Every figure is a job of one wildcard rule reading only netCDF results, so restyling one
# reruns nothing else.  Inputs per figure: FIGURE_INPUTS (common.smk); captions for
# `snakemake --report`: workflow/report/figures.rst.


rule figure:
    """A figure of the paper (or of our studies), as PNG for the report and PDF."""
    input:
        unpack(figure_inputs),
    output:
        png=report(
            "results/figures/{name}.png",
            caption="../report/figures.rst",
            category="Figures",
            labels={"figure": "{name}"},
        ),
        pdf="results/figures/{name}.pdf",
    log:
        "results/logs/figures/{name}.log",
    benchmark:
        "results/benchmarks/figures/{name}.tsv"
    wildcard_constraints:
        name="|".join(FIGURE_INPUTS),
    params:
        figure="{name}",
        cfg=params_of("figures"),
        code=code_version("figures"),
    script:
        "../scripts/figure.py"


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
    log:
        "results/logs/figures/claims.log",
    benchmark:
        "results/benchmarks/figures/claims.tsv"
    params:
        figure="claims",
        cfg=params_of("figures"),
        code=code_version("figures"),
    script:
        "../scripts/figure.py"
