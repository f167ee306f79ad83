from _log import to_log
from chuteflow import fits

log = to_log(snakemake)  # noqa: F821
fits.run_scene(snakemake.input.profile, snakemake.params.cfg, snakemake.output[0], log)  # noqa: F821
