from _log import to_log
from chuteflow.simulate import pack

log = to_log(snakemake)  # noqa: F821
pack.run(snakemake.wildcards.packing, snakemake.params.cfg, snakemake.output[0], log)  # noqa: F821
