# The widths campaign: the headline beta(2b) at the four vertical widths, 8 seeds x 4
# measured windows (an overlay on config/config.yaml; no tilts, no rotation-blocked variant),
#   snakemake --cores N --configfile config/widths.yaml
# Its profiles give the seed-level variance (python -m chuteflow seed-variance) that the
# few-seed presets' errors rest on, and its two seed halves the split-half check
# (python -m chuteflow realisation-check).  Cost: README "Presets: what a run costs and gives"; its small outputs are
# committed under studies/margins/ (the band 2 x 2b from the ends, the default since
# 2026-12-15; studies/widths/ holds the same campaign with margins of 2b).
run_name: widths                # results/widths/: beside the default run's results/
scenes:
  widths: [10, 16, 28, 44]
  tilts: []
  seeds: [1, 2, 3, 4, 5, 6, 7, 8]
  blocked_widths: []
simulate:
  measure_windows: 4

fit:
  seed_variance: null           # the campaign's errors are its own (it makes the variance file)
