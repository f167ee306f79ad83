# The configs the margins campaign ran with (snakemake --configfile order): `snakemake
# studies/margins/post/summary.csv --cores 1` reanalyses its profiles with them.
configfiles: [config/config.yaml, config/widths.yaml, studies/margins/overlay.yaml]
