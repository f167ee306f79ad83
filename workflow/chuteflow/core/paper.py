"""The paper's values, in one table (Pouliquen & Gutfraind, Phys. Rev. E 53, 552, 1996).

Everything that compares with the paper or uses its parameters as a baseline reads them from
here: the model's baseline (eq. 4 with the paper's alpha, dtau, phi), the claims table, the
figures' reference lines.  Our DEM's values are results to measure, never tuned to these.
"""
ALPHA = 0.43                  # eq. 4, fitted at 2b = 16 (section V)
DTAU = 0.9                    # eq. 4, rho g d
PHI_DEG = 18.0                # wall friction angle used for the tilted bins (21 measured statically)
BETA = 5.0                    # shear-zone thickness, d, independent of 2b (experiment, Fig. 6)
BETA_NEDDERMAN = 10.0         # Nedderman & Laohakul's shear-zone thickness, d
SLIP_FREE = 0.6               # wall slip velocity, MD in a 15 d bin
SLIP_BLOCKED = 0.8            # the same with rotation blocked
CONCENTRATION_LAYER = 10.0    # concentration boundary layer, d
WALL_FRICTION_DEG = 18.0      # effective wall friction, MD
VALIDITY_DEG = 59.0           # the model predicts u < 0 at the lower wall above about this tilt
FLOW_LIMIT_DEG = 69.0         # flow only for theta < 90 - delta, delta = 21 deg

PARAMETERS = {"alpha": ALPHA, "dtau": DTAU, "phi_deg": PHI_DEG}
