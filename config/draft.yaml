# Draft preset: one seed per scene, 4 measured windows (an overlay on config/config.yaml),
#   snakemake --cores N --configfile config/draft.yaml
# For trying a change end to end at a fraction of the default's DEM cost. Every figure is
# made; β's standard error rests on the windows of one seed only (no seed-to-seed part), and
# 4 windows are the fewest that weight the model fits (model.MIN_WEIGHT_SAMPLES). What it
# costs and achieves, measured: README "Presets: what a run costs and gives" (python -m chuteflow presets-table).
run_name: draft                # results/draft/: beside the default run's results/
scenes:
  seeds: [1]
simulate:
  measure_windows: 4
pack:
  margin_widths: 1.0            # the band 2b from plate and lid: about half the DEM cost, but the
                                #   ends' imprint moves beta at 2b = 44 (-0.7 d) and the balance at
                                #   28 and 44: studies/margins/compare.md
fit:
  seed_variance: data/seed_variance_1x2b.nc  # the campaign with the same 2b margins (data/README.md)
