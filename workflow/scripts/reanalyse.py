from _log import to_log
from chuteflow.stages import reanalyse

log = to_log(snakemake)  # noqa: F821
m = snakemake.params.manifest  # noqa: F821
reanalyse.study_post(f"studies/{snakemake.wildcards.study}",  # noqa: F821
                     snakemake.params.staging, m["configfiles"], log, m["commit"])  # noqa: F821
