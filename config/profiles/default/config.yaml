# Local default profile: `snakemake --profile config/profiles/default`
cores: 2
printshellcmds: false
rerun-incomplete: true
keep-going: false
latency-wait: 5
