# Every figure is a job of one wildcard rule reading only netCDF results.  All figure jobs
# share the figures stage's code hash (chuteflow/core/config.py STAGE_MODULES), so restyling one
# figure's code reruns every figure, but nothing upstream of them.  The figures and their
# inputs: chuteflow/figures/registry.py (made into paths in common.smk); captions for
# `snakemake --report`: workflow/report/figures.rst.


rule figure:
    """A figure of the paper (or of our studies), as PNG for the report and PDF."""
    input:
        unpack(figure_inputs),
    output:
        png=report(
            f"{RESULTS}figures/{{name}}.png",
            caption="../report/figures.rst",
            category="Figures",
            labels={"figure": "{name}"},
        ),
        pdf=f"{RESULTS}figures/{{name}}.pdf",
    log:
        f"{RESULTS}logs/figures/{{name}}.log",
    benchmark:
        f"{RESULTS}benchmarks/figures/{{name}}.tsv"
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
        **CLAIMS_INPUTS,
    output:
        report(
            f"{RESULTS}summary.csv", caption="../report/claims.rst", category="Claims"
        ),
    log:
        f"{RESULTS}logs/figures/claims.log",
    benchmark:
        f"{RESULTS}benchmarks/figures/claims.tsv"
    params:
        cfg=params_of("figures"),
        code=code_version("claims"),
    script:
        "../scripts/claims.py"


rule tables:
    """The report's tables: every scene's widths with their errors, every DEM run's
    steady-state and overlap diagnostics."""
    input:
        fits=[f"{RESULTS}fits/{g}.nc" for g in GROUP_IDS],
        runs=[f"{RESULTS}runs/{s.id}.nc" for g in GROUP_IDS for s in GROUPS[g]],
    output:
        widths=report(
            f"{RESULTS}tables/widths.csv",
            caption="../report/widths.rst",
            category="Tables",
        ),
        runs=report(
            f"{RESULTS}tables/runs.csv",
            caption="../report/runs.rst",
            category="Tables",
        ),
    log:
        f"{RESULTS}logs/figures/tables.log",
    params:
        code=code_version("tables"),
    script:
        "../scripts/tables.py"
