# Paper-grade statistics for beta(2b): an overlay on config/config.yaml,
#   snakemake --cores N --configfile config/paper.yaml
# 10 seeds x 8 measured windows per scene. With the seed and window scatter measured in the
# trade study (var(beta) = s_seed^2/n + s_window^2/(n m); 2b = 44: s_seed ~ 0.36 d,
# s_window ~ 0.8 d) this gives a standard error <= 0.15 d at every width; the default
# (2 seeds x 3 windows) gives 0.2-0.3 d. Cost: see README "Presets: what a run costs and gives".
run_name: paper                # results/paper/: beside the default run's results/
scenes:
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
simulate:
  measure_windows: 8
  max_travel: 250.0
