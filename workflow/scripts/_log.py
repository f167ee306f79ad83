"""Shared by the scripts: send the rule's stderr to its log file, line-buffered."""
import sys


def to_log(snakemake):
    if snakemake.log:
        sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: SIM115 - open for the job
    return sys.stderr
