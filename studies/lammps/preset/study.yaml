# The configs the LAMMPS preset's runs ran with (snakemake --configfile order) and the commit
# they ran at (its DEM, profile and fit code is HEAD's: no change since): `snakemake
# studies/lammps/preset/post/summary.csv --cores 1` reanalyses its profiles and fits with them.
configfiles: [config/config.yaml, config/lammps.yaml]
commit: 643c27f
