from _log import to_log
from chuteflow import tradeoff

log = to_log(snakemake)  # noqa: F821
tradeoff.run_point_io(snakemake.wildcards.point, snakemake.params.cfg,  # noqa: F821
                      snakemake.output[0], log)  # noqa: F821
