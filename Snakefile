# chuteflow: DEM reproduction of Pouliquen & Gutfraind, Phys. Rev. E 53, 552 (1996).
# Stages: pack -> simulate -> profile -> fit -> model -> figures (see README.md).
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "config/schema/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/pack.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/profile.smk"
include: "workflow/rules/fit.smk"
include: "workflow/rules/model.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/tradeoff.smk"
include: "workflow/rules/studies.smk"


rule all:
    default_target: True
    input:
        ALL_FIGURES,
        f"{RESULTS}summary.csv",
        f"{RESULTS}model/predictions.nc",
        f"{RESULTS}fits/beta_vs_width.nc",
        f"{RESULTS}tables/widths.csv",
        f"{RESULTS}tables/runs.csv",
