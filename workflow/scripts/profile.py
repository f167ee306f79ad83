from _log import to_log
from chuteflow.stages import profile

log = to_log(snakemake)  # noqa: F821
profile.run(list(snakemake.input.runs), snakemake.params.cfg, snakemake.output[0], log)  # noqa: F821
