# SLURM profile (snakemake-executor-plugin-slurm): only what every site shares.
#   snakemake --profile config/profiles/slurm [--configfile ...]
# Resources (runtime in minutes, mem_mb) live in the rules (workflow/rules/*.smk), sized
# from the measured benchmarks and multiplied by the attempt, so a retry asks for more.
# Fits, model, figures and claims run on the submitting host (localrules, common.smk).
#
# Site values, set by the user (on the command line, or in a copy of this profile):
#   --default-resources slurm_partition=<partition> slurm_account=<account>
#       without them SLURM's default partition is used and the plugin guesses the account;
#   --slurm-status-command squeue
#       on a cluster without SLURM accounting (sacct fails there), as in the test suite.
# MPI runs (simulate.engine: lammps with simulate.lammps.ranks: N > 1) need nothing here: the
# simulate rule gives such a job tasks=N, cpus_per_task=1 and an `mpi` starter, so the
# executor submits it with --ntasks=N --cpus-per-task=1 and the job's script starts the N
# ranks itself, with the mpich wheel's mpiexec (Hydra, which starts ranks through SLURM
# inside an allocation; not yet run on a real multi-node cluster). A site whose srun speaks
# PMI to that MPICH may start them with srun instead:
#   --set-resources "simulate:mpi='srun --mpi=pmi2'"      (untested)
executor: slurm
jobs: 50
latency-wait: 30
rerun-incomplete: true
retries: 1
