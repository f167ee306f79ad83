# The configs the margins campaign ran with (snakemake --configfile order) and the commit its
# runs ran at (seed 7 of 2b = 28 at db8dcb9: the same configs): `snakemake
# studies/margins/post/summary.csv --cores 1` reanalyses its profiles with them.
configfiles: [config/config.yaml, config/widths.yaml, studies/margins/overlay.yaml]
commit: e66440c
