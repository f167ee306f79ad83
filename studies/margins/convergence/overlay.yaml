# Convergence of the margins: the band 3 x 2b from plate and lid at 2b = 10 and 16 (seeds 1-4),
# over config/widths.yaml (session 7 check of the 2 x 2b default).
run_name: margins3
pack:
  margin_widths: 3.0
