from _log import to_log
from chuteflow.simulate import mpirun

# a LAMMPS run on simulate.lammps.ranks MPI ranks (simulate.smk chooses this script then)
log = to_log(snakemake)  # noqa: F821
mpirun.launch(snakemake.wildcards.scene, snakemake.input.packing,  # noqa: F821
              snakemake.params.cfg, snakemake.output[0], log,  # noqa: F821
              launcher=snakemake.resources.mpi, threads=snakemake.threads)  # noqa: F821
