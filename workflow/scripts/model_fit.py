from _log import to_log
from chuteflow.stages import model

log = to_log(snakemake)  # noqa: F821
model.run_fit(snakemake.input.calibration, list(snakemake.input.profiles),  # noqa: F821
              snakemake.params.cfg, snakemake.output[0], log)  # noqa: F821
