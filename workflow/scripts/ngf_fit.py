from _log import to_log
from chuteflow.stages import ngf

log = to_log(snakemake)  # noqa: F821
ngf.run_fit(snakemake.input.calibration, snakemake.params.cfg, snakemake.output[0], log,  # noqa: F821
            rheology_path=(snakemake.input.rheology or [None])[0])  # noqa: F821
