# The configs the campaign ran with (snakemake --configfile order): `snakemake
# studies/widths/post/summary.csv --cores 1` reanalyses its profiles with them.
configfiles: [config/config.yaml, config/widths.yaml, studies/widths/overlay.yaml]
