# The campaign with the band 2b from plate and lid (the default until 2026-12-15), over
# config/widths.yaml.
pack:
  margin_widths: 1.0
