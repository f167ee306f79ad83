from _log import to_log
from chuteflow.tradeoff import run as tradeoff_run

log = to_log(snakemake)  # noqa: F821
tradeoff_run.run_dem_io(snakemake.wildcards.run, snakemake.params.cfg,  # noqa: F821
                        snakemake.output[0], log)  # noqa: F821
