"""The claims rule: unpack snakemake.*, write the claims table."""
from _log import to_log
from chuteflow.claims import stage as claims

to_log(snakemake)  # noqa: F821
claims.make(dict(snakemake.input), list(snakemake.output),  # noqa: F821
            snakemake.params.cfg.get("figures", snakemake.params.cfg))  # noqa: F821
