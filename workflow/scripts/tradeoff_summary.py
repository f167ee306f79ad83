from _log import to_log
from chuteflow.tradeoff import analysis as tradeoff

to_log(snakemake)  # noqa: F821
tradeoff.summarise_io(list(snakemake.input), snakemake.params.cfg, snakemake.output[0])  # noqa: F821
