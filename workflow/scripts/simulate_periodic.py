from _log import to_log
from chuteflow.simulate import periodic

log = to_log(snakemake)  # noqa: F821
periodic.run(snakemake.wildcards.scene, snakemake.params.cfg,  # noqa: F821
             snakemake.output[0], log)  # noqa: F821
