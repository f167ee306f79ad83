"""One adapter for every figure rule: the rule's name picks the figure function."""
from _log import to_log
from chuteflow.figures import stage as figures

to_log(snakemake)  # noqa: F821
figures.make(snakemake.params.figure, dict(snakemake.input),  # noqa: F821
             list(snakemake.output), snakemake.params.cfg)  # noqa: F821
