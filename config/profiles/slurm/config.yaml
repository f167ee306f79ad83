# SLURM profile (snakemake-executor-plugin-slurm):
#   snakemake --profile config/profiles/slurm [--configfile ...]
# Per-rule resources come from the measured benchmarks (README, "Running on a cluster"):
# the DEM runs dominate; 2b = 44 takes ~25 min of one core with the default config.
executor: slurm
jobs: 50
latency-wait: 30
rerun-incomplete: true
retries: 1
default-resources:
  slurm_partition: debug
  runtime: 10
  mem_mb: 500
  cpus_per_task: 1
set-resources:
  pack:
    runtime: 20
    mem_mb: 1000
  simulate:
    runtime: 60
    mem_mb: 2000
  profile:
    runtime: 15
    mem_mb: 3000
# Without SLURM accounting, sacct fails: ask squeue for job states instead.
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 2
