from _log import to_log
from chuteflow import fits

to_log(snakemake)  # noqa: F821
fits.run_beta_vs_width(list(snakemake.input), snakemake.params.cfg, snakemake.output[0])  # noqa: F821
