from _log import to_log
from chuteflow.stages import tables

to_log(snakemake)  # noqa: F821
tables.run(snakemake.input.fits, snakemake.input.runs,  # noqa: F821
           snakemake.output.widths, snakemake.output.runs)  # noqa: F821
