from _log import to_log
from chuteflow.stages import model

log = to_log(snakemake)  # noqa: F821
model.run_dtau_laws(list(snakemake.input.profiles), snakemake.params.cfg,  # noqa: F821
                    snakemake.output[0], log)  # noqa: F821
