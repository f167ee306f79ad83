from _log import to_log
from chuteflow.stages import fit

log = to_log(snakemake)  # noqa: F821
fit.run_scene(snakemake.input.profile, snakemake.params.cfg, snakemake.output[0], log,  # noqa: F821
              seed_variance=snakemake.input.get("seed_variance") or None)  # noqa: F821
