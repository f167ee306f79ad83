# The configs the LAMMPS equivalence runs ran with (snakemake --configfile order) and the commit
# they ran at (each file as it was then, over today's config.yaml for keys added since; the
# band was 2b from plate and lid, the default then): `snakemake studies/lammps/post/summary.csv
# --cores 1` reanalyses its profiles and fits with them. 2b = 28 ran at 206358d with
# studies/lammps/w28.yaml over config/lammps.yaml (scenes.yaml lists the widths for the reanalysis).
configfiles: [config/config.yaml, config/lammps.yaml, studies/lammps/scenes.yaml]
commit: 9b8b5f0
