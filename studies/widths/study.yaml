# The configs the campaign ran with (snakemake --configfile order) and the commit its runs ran
# at (each file is read as it was then, over today's config.yaml for keys added since):
# `snakemake studies/widths/post/summary.csv --cores 1` reanalyses its profiles with them.
configfiles: [config/config.yaml, config/widths.yaml, studies/widths/overlay.yaml]
commit: 4e03a6c
