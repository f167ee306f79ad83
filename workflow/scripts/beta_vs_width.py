from _log import to_log
from chuteflow.stages import fit

to_log(snakemake)  # noqa: F821
fit.run_beta_vs_width(list(snakemake.input), snakemake.params.cfg, snakemake.output[0])  # noqa: F821
