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
executor: slurm
jobs: 50
latency-wait: 30
rerun-incomplete: true
retries: 1
