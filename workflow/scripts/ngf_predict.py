from _log import to_log
from chuteflow.stages import ngf

log = to_log(snakemake)  # noqa: F821
ngf.run_predict(snakemake.input.params, snakemake.input.eyring,  # noqa: F821
                list(snakemake.input.profiles), snakemake.params.cfg,  # noqa: F821
                snakemake.output[0], log)  # noqa: F821
