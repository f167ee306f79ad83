"""The soft contacts of the LAMMPS engine: stiffness, damping, time step.

gran/hooke/history: normal force kn delta - m_eff gamma_n v_n, tangential spring
kt = kt_ratio kn with damping gamma_t = gamma_n / 2 (dampflag 1), Coulomb-capped at mu F_n.
With a constant gamma_n the restitution depends on the pair's effective mass; `restitution`
is that of a head-on collision of two mean grains (d = 1, m_eff = pi / 8): lighter pairs are
less damped (bouncier), heavier pairs and grains against frozen rods more."""
from __future__ import annotations

import math
from dataclasses import dataclass

M_EFF_MEAN = math.pi / 8   # two d = 1 disks of density 1: m = pi/4, m_eff = m/2


def damping_ratio(restitution: float) -> float:
    """zeta of a damped linear spring with that restitution (e <= 0: critical, 1)."""
    if restitution <= 0.0:
        return 1.0
    ln_e = math.log(restitution)
    return -ln_e / math.sqrt(math.pi ** 2 + ln_e ** 2)


@dataclass(frozen=True)
class LammpsNumerics:
    dt: float
    kn: float                # normal stiffness (m g per d of overlap: rho_s g d^2 in 2D)
    kt_ratio: float          # kt / kn
    restitution: float       # head-on, two mean grains
    skin: float = 0.2        # neighbour-list skin (d)
    min_steps_per_contact: float = 10.0
    ranks: int = 1           # MPI ranks the one LAMMPS instance spans (chuteflow.simulate.mpirun)

    @classmethod
    def from_params(cls, q: dict) -> "LammpsNumerics":
        return cls(dt=float(q["dt"]), kn=float(q["kn"]), kt_ratio=float(q["kt_ratio"]),
                   restitution=float(q["restitution"]), skin=float(q.get("skin", 0.2)),
                   min_steps_per_contact=float(q.get("min_steps_per_contact", 10.0)),
                   ranks=int(q.get("ranks", 1)))

    @property
    def gamma_n(self) -> float:
        """gamma_n giving `restitution` to the mean pair: 2 zeta omega_0."""
        return 2.0 * damping_ratio(self.restitution) * math.sqrt(self.kn / M_EFF_MEAN)

    def contact_time(self, m_eff: float) -> float:
        """Duration of a head-on collision of a pair of effective mass m_eff (inf when
        overdamped: the contact then never ends by itself)."""
        w2 = self.kn / m_eff - (0.5 * self.gamma_n) ** 2
        return math.pi / math.sqrt(w2) if w2 > 0 else math.inf

    def check(self, r_min: float) -> float:
        """Steps per contact of the lightest pair (two smallest grains); ValueError if the
        step resolves a contact in fewer than `min_steps_per_contact` steps."""
        m = math.pi * r_min ** 2
        t_c = min(self.contact_time(0.5 * m), math.pi * math.sqrt(0.5 * m / self.kn))
        steps = t_c / self.dt
        if steps < self.min_steps_per_contact:
            raise ValueError(
                f"simulate.lammps.dt = {self.dt:g} resolves the contact of the smallest "
                f"grains (t_c = {t_c:.3g}) in {steps:.1f} steps, fewer than "
                f"{self.min_steps_per_contact:g}: lower dt or kn")
        return steps
