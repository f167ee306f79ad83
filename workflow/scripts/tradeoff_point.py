from _log import to_log
from chuteflow.tradeoff import analysis as tradeoff

log = to_log(snakemake)  # noqa: F821
tradeoff.analyse_point_io(snakemake.wildcards.point, list(snakemake.input),  # noqa: F821
                          snakemake.params.cfg, snakemake.output[0], log)  # noqa: F821
