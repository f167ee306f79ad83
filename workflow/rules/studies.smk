# A committed study's post-fit stages with the current code: `snakemake
# studies/<study>/post/summary.csv --cores 1` re-runs eq. 4, NGF, the dtau laws, the claims
# and the figures on studies/<study>/profiles and fits/ (no DEM run), with the configs its
# study.yaml names as they were at its commit, and replaces studies/<study>/post/.  Study list: STUDIES (common.smk).


rule reanalyse_study:
    """The model, claims and figures of a committed study, from its profiles and fits."""
    input:
        unpack(study_inputs),
    output:
        summary="studies/{study}/post/summary.csv",
        model=directory("studies/{study}/post/model"),
        figures=directory("studies/{study}/post/figures"),
    log:
        f"{RESULTS}logs/studies/{{study}}.log",
    wildcard_constraints:
        study="|".join(STUDIES) or "no-study",
    params:
        manifest=study_manifest,
        staging=f"{RESULTS}studies/{{study}}",
        code=code_version("reanalyse"),
    script:
        "../scripts/reanalyse.py"
