from _log import to_log
from chuteflow import simulate

log = to_log(snakemake)  # noqa: F821
simulate.run(snakemake.wildcards.scene, snakemake.input.packing,  # noqa: F821
             snakemake.params.cfg, snakemake.output[0], log)  # noqa: F821
