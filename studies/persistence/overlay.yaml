# The contact-persistence control: the widths campaign's scenes with Chipmunk's default
# contact persistence (3 steps), over config/widths.yaml, seeds 1-4 at 2b = 10 and 16:
#   snakemake results/widths/runs/w16_t0_lid_free_s1.nc ... --cores 1 \
#     --configfile config/widths.yaml studies/persistence/overlay.yaml
simulate:
  numerics:
    collision_persistence: 3
