# The rotation-blocked 2b = 16 bin (paper section IV) with the widths campaign's statistics:
# 8 seeds x 4 measured windows, the band 2b from plate and lid (scenes.blocked_margin_widths,
# the default: with the band 2 x 2b from the ends both seeds jammed), over config/widths.yaml:
#   snakemake results/blocked/fits/w16_t0_lid_blocked.nc --cores 1 \
#     --configfile config/widths.yaml studies/blocked/overlay.yaml
run_name: blocked
scenes:
  widths: [16]
  blocked_widths: [16]
  blocked_margin_widths: 1.0
