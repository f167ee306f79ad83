"""The material on its own: homogeneous simple shear of the chute's disks at imposed pressure.

Lees-Edwards boundaries (a periodic, sheared triclinic box: `fix deform/pressure` with
`xy erate/rescale` and `remap v`), no walls and no gravity, so the stress is uniform and
the inertial number I = gamma_dot d / sqrt(P / rho_s) is one number per run (GDR MiDi 2004;
da Cruz et al. 2005).  The normal stress across the shear (P_yy) is held at its target by
the box height (`y pressure`, a proportional controller on the relative error); P_xx is
free.  The grains are the chute's: diameters, number fraction, density 1 (2D: m = pi r^2),
disk inertia, and the LAMMPS engine's contact law (gran/hooke/history with the kn, kt and
damping of `simulate.lammps`: chuteflow.engines.lammps.params).

The stresses are the contact (virial) part from LAMMPS plus the kinetic part of the
velocity fluctuations about the imposed linear profile, computed here.  A run reports
the time series of both; chuteflow.lab.rheology reduces them to mu(I) and phi(I).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .library import commands as send
from .library import instance, load
from .params import LammpsNumerics


@dataclass(frozen=True)
class ShearCell:
    """One simple-shear run: n_grains disks at pressure `pressure` (rho_s g d, i.e. the
    chute's stress unit with the grain density), inertial number `inertial_number`."""
    inertial_number: float
    pressure: float = 20.0
    n_grains: int = 1000
    strain: float = 8.0            # total shear strain of the run
    settle_strain: float = 2.0     # strain before the averages start
    sample_strain: float = 0.02    # strain between samples
    gain: float = 0.05           # controller: dL/dt = L gain (P_t - P) / P_t
    seed: int = 1
    diameters: tuple = (0.8, 1.2)
    fraction_small: float = 0.5
    friction: float = math.tan(math.radians(19.5))
    start_fraction: float = 0.5    # solid fraction of the random start before compression

    def __post_init__(self):
        if not (1e-6 <= self.inertial_number <= 1.0):
            raise ValueError(f"shear cell: inertial_number = {self.inertial_number:g} is "
                             f"outside 1e-6 .. 1")
        if self.pressure <= 0:
            raise ValueError(f"shear cell: pressure = {self.pressure:g} must be > 0")
        if self.n_grains < 100:
            raise ValueError(f"shear cell: n_grains = {self.n_grains} is too few (>= 100)")
        if not 0 <= self.settle_strain < self.strain:
            raise ValueError("shear cell: settle_strain must lie in [0, strain)")

    @property
    def shear_rate(self) -> float:
        """gamma_dot = I sqrt(P / rho_s) / d (rho_s = 1, d = 1)."""
        return self.inertial_number * math.sqrt(self.pressure)


def start_configuration(cell, aspect: float = 1.0):
    """Radii, x, y and the box's width and height (height = aspect x width) of a loose
    random start: grains on a jittered square lattice at `start_fraction`, the bidisperse
    mix shuffled (no overlaps)."""
    rng = np.random.default_rng(cell.seed)
    n = cell.n_grains
    n_small = int(round(cell.fraction_small * n))
    d = np.array([cell.diameters[0]] * n_small + [cell.diameters[1]] * (n - n_small))
    rng.shuffle(d)
    area = float(np.sum(math.pi * (0.5 * d) ** 2))
    side = math.sqrt(area / (cell.start_fraction * aspect))
    m = math.ceil(math.sqrt(n / aspect))
    pitch = min(side / m, aspect * side / math.ceil(n / m))
    if pitch < max(cell.diameters):
        raise ValueError("shear cell: start_fraction too high for a lattice start")
    idx = np.arange(n)
    slack = 0.5 * (pitch - d)
    x = (idx % m + 0.5) * pitch + rng.uniform(-1, 1, n) * slack
    y = (idx // m + 0.5) * pitch + rng.uniform(-1, 1, n) * slack
    return 0.5 * d, x, y, side, aspect * side


def commands(cell, numerics: LammpsNumerics, width: float, height: float) -> list[str]:
    """Box, contact law and integration (no deformation yet)."""
    kn = numerics.kn
    kt = numerics.kt_ratio * kn
    gn = numerics.gamma_n
    return ["units lj", "dimension 2", "atom_style sphere",
            # serial, unsorted: local atom i is grain i
            "atom_modify map array sort 0 0.0",
            "boundary p p p", "comm_modify vel yes",
            f"region box prism 0 {width:.10g} 0 {height:.10g} -0.5 0.5 0 0 0",
            "create_box 1 box"], [
            "set type 1 density/disc 1.0",
            (f"pair_style gran/hooke/history {kn:.10g} {kt:.10g} {gn:.10g} {0.5 * gn:.10g} "
            f"{cell.friction:.10g} 1"),
            "pair_coeff * *",
            f"neighbor {numerics.skin:g} bin", "neigh_modify delay 0 every 1 check yes",
            "fix integrate all nve/sphere disc", "fix enforce2d all enforce2d",
            f"timestep {numerics.dt:.10g}", "thermo 0",
            # the contact stress only: the kinetic part is computed about the shear profile
            "compute pv all pressure NULL virial"]


class PeriodicCell:
    """A LAMMPS instance holding a doubly periodic cell of the chute's disks, compressed
    at rest to the target pressure by `compress()`; subclasses drive it."""

    aspect = 1.0

    def __init__(self, cell, numerics: LammpsNumerics, progress=None):
        self.cell, self.numerics = cell, numerics
        numerics.check(0.5 * min(cell.diameters))
        self.progress = progress or (lambda msg: None)
        self.lmp = instance(load())
        self.radius, x, y, width, height = start_configuration(cell, self.aspect)
        head, body = commands(cell, numerics, width, height)
        self._cmds(head)
        n = cell.n_grains
        pos = np.column_stack([x, y, np.zeros(n)]).ravel()
        self.lmp.create_atoms(n, list(range(1, n + 1)), [1] * n, pos.tolist())
        for i, r in enumerate(self.radius):
            self.lmp.command(f"set atom {i + 1} diameter {2 * r:.10g}")
        self._cmds(body)

    def _cmds(self, cmds):
        send(self.lmp, cmds)

    # --- state -----------------------------------------------------------------------
    def box(self) -> tuple[float, float, float]:
        lo, hi, xy, _yz, _xz, _p, _c = self.lmp.extract_box()
        return hi[0] - lo[0], hi[1] - lo[1], xy

    def virial(self) -> np.ndarray:
        """P_xx, P_yy, P_xy of the contacts (LAMMPS sign: compression positive)."""
        from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
        v = self.lmp.numpy.extract_compute("pv", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
        return np.array([v[0], v[1], v[3]])

    def atoms(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.cell.n_grains
        x = np.array(self.lmp.numpy.extract_atom("x")[:n, :2])
        v = np.array(self.lmp.numpy.extract_atom("v")[:n, :2])
        return x, v

    # --- stages ----------------------------------------------------------------------
    def compress(self, max_time: float = 2000.0, tol: float = 0.02) -> float:
        """Isotropic compression at rest to P_xx = P_yy = target; the time it took."""
        p = self.cell.pressure
        rate = 0.05
        self._cmds([(f"fix deform all deform/pressure 1 x pressure {p:.10g} {rate:g} "
                    f"y pressure {p:.10g} {rate:g} couple xy normalize/pressure yes "
                    f"max/rate 0.01 remap x"),
                    "fix_modify deform press pv",
                    "fix damp all viscous 0.5"])
        t, chunk = 0.0, 2000
        while t < max_time:
            self._cmds([f"run {chunk}"])
            t += chunk * self.numerics.dt
            pxx, pyy, _ = self.virial()
            if abs(0.5 * (pxx + pyy) / p - 1) < tol and self._kinetic_per_grain() < 1e-6 * p:
                break
        self._cmds(["unfix damp", "unfix deform"])
        return t

    def _kinetic_per_grain(self) -> float:
        _, v = self.atoms()
        m = math.pi * self.radius ** 2
        return float(np.sum(0.5 * m * np.sum(v ** 2, axis=1)) / self.cell.n_grains)

    def close(self):
        self.lmp.close()


class ShearRun(PeriodicCell):
    """Simple shear (Lees-Edwards) of a ShearCell; `run()` returns the samples as arrays."""

    def run(self) -> dict:
        """Shear at the cell's rate, holding P_yy: samples every `sample_strain`."""
        c = self.cell
        rate = c.shear_rate
        t_compress = self.compress()
        lx, ly, _ = self.box()
        x, _ = self.atoms()
        # start from the affine profile, so no transient wave crosses the box
        v0 = rate * (x[:, 1] - 0.5 * ly)
        self._set_vx(v0)
        self._cmds([(f"fix deform all deform/pressure 1 xy erate/rescale {rate:.10g} "
                    f"y pressure {c.pressure:.10g} {c.gain:g} normalize/pressure yes "
                    f"max/rate {max(0.1 * rate, 1e-5):.6g} remap v flip yes"),
                    "fix_modify deform press pv"])
        steps = max(1, int(round(c.sample_strain / (rate * self.numerics.dt))))
        n_samples = int(math.ceil(c.strain / c.sample_strain))
        out = {k: np.zeros(n_samples) for k in
               ("strain", "pxx", "pyy", "pxy", "kxx", "kyy", "kxy", "fraction",
                "profile_rate", "height")}
        m = math.pi * self.radius ** 2
        area_grains = float(np.sum(math.pi * self.radius ** 2))
        t0, last = time.perf_counter(), 0.0
        self._cmds(["run 0"])
        for i in range(n_samples):
            self._cmds([f"run {steps} pre no post no"])
            lx, ly, _ = self.box()
            x, v = self.atoms()
            pxx, pyy, pxy = self.virial()
            yy = x[:, 1] - (x[:, 1].min() + x[:, 1].max()) * 0.5
            fit = np.polyfit(x[:, 1], v[:, 0], 1)
            dv = v - np.column_stack([np.polyval(fit, x[:, 1]), np.zeros_like(yy)])
            area = lx * ly
            out["strain"][i] = (i + 1) * steps * self.numerics.dt * rate
            out["pxx"][i], out["pyy"][i], out["pxy"][i] = pxx, pyy, pxy
            out["kxx"][i] = np.sum(m * dv[:, 0] ** 2) / area
            out["kyy"][i] = np.sum(m * dv[:, 1] ** 2) / area
            out["kxy"][i] = np.sum(m * dv[:, 0] * dv[:, 1]) / area
            out["fraction"][i] = area_grains / area
            out["profile_rate"][i] = fit[0]
            out["height"][i] = ly
            now = time.perf_counter()
            if now - last > 15 or i == n_samples - 1:
                done = (i + 1) / n_samples
                el = now - t0
                self.progress(f"I = {c.inertial_number:.3g}, P = {c.pressure:g}: "
                              f"{100 * done:.0f}% (strain {out['strain'][i]:.2f}), "
                              f"{el / done * (1 - done):.0f} s left")
                last = now
        out["wall_seconds"] = time.perf_counter() - t0
        out["compress_time"] = t_compress
        out["steps_per_sample"] = steps
        return out

    def _set_vx(self, vx: np.ndarray) -> None:
        n = self.cell.n_grains
        v = self.lmp.numpy.extract_atom("v")
        v[:n, 0] = vx
        v[:n, 1] = 0.0
        self.lmp.numpy.extract_atom("omega")[:n, :] = 0.0


@dataclass(frozen=True)
class KolmogorovCell:
    """The creep test: a doubly periodic cell (height = aspect x width) driven by a body
    force f(y) = f_0 sin(2 pi y / L_y) along x on every grain, at imposed p_yy.  The shear
    stress then varies as cos(2 pi y / L_y) with amplitude mu_max P: the grains flow where
    |tau|/P exceeds mu_s and creep in between, where only nonlocal effects move them
    (the geometry of Kim & Kamrin 2020; Gaume et al. 2020)."""
    mu_max: float = 0.36
    pressure: float = 20.0
    n_grains: int = 1000
    aspect: float = 2.0
    duration: float = 2000.0       # time of the forced run (sqrt(d/g))
    settle_time: float = 400.0     # time before the averages start
    sample_time: float = 1.0
    bin_width: float = 1.0
    gain: float = 0.05
    seed: int = 1
    diameters: tuple = (0.8, 1.2)
    fraction_small: float = 0.5
    friction: float = math.tan(math.radians(19.5))
    start_fraction: float = 0.5

    def __post_init__(self):
        if not 0 < self.mu_max < 1:
            raise ValueError(f"Kolmogorov cell: mu_max = {self.mu_max:g} must lie in (0, 1)")
        if not 0 <= self.settle_time < self.duration:
            raise ValueError("Kolmogorov cell: settle_time must lie in [0, duration)")


class KolmogorovRun(PeriodicCell):
    """The forced cell; `run()` returns the time-averaged profiles across y (in blocks)."""

    def __init__(self, cell: KolmogorovCell, numerics: LammpsNumerics, progress=None):
        self.aspect = cell.aspect
        super().__init__(cell, numerics, progress)
        self._cmds(["compute sa all stress/atom NULL virial"])

    def run(self, n_blocks: int = 5) -> dict:
        c = self.cell
        t_compress = self.compress()
        lx, ly, _ = self.box()
        area_grains = float(np.sum(math.pi * self.radius ** 2))
        f0 = 2 * math.pi * c.mu_max * c.pressure * lx / area_grains   # tau amplitude mu_max P
        self._cmds([f"variable fx atom mass*{f0:.10g}*sin(2*PI*(y-ylo)/ly)",
                    "fix kolmogorov all addforce v_fx 0.0 0.0",
                    (f"fix deform all deform/pressure 1 y pressure {c.pressure:.10g} "
                    f"{c.gain:g} normalize/pressure yes max/rate 1e-3 remap x"),
                    "fix_modify deform press pv", "run 0"])
        steps = max(1, int(round(c.sample_time / self.numerics.dt)))
        n_samples = int(math.ceil(c.duration / c.sample_time))
        n_settle = int(math.ceil(c.settle_time / c.sample_time))
        n_bins = max(8, int(round(ly / c.bin_width)))
        m = math.pi * self.radius ** 2
        names = ("mass", "momentum", "sxx", "syy", "sxy", "grain_area")
        acc = {k: np.zeros((n_blocks, n_bins)) for k in names}
        per_block = np.array_split(np.arange(n_samples - n_settle), n_blocks)
        block_of = np.empty(n_samples - n_settle, int)
        for b, idx in enumerate(per_block):
            block_of[idx] = b
        t0, last = time.perf_counter(), 0.0
        heights = np.zeros(n_samples)
        for i in range(n_samples):
            self._cmds([f"run {steps} pre no post no"])
            lx, ly, _ = self.box()
            heights[i] = ly
            if i >= n_settle:
                x, v = self.atoms()
                s = self._stress_atom()
                lo = self.lmp.extract_box()[0][1]
                k = np.clip(((x[:, 1] - lo) / ly * n_bins).astype(int), 0, n_bins - 1)
                vx = v[:, 0] - np.sum(m * v[:, 0]) / np.sum(m)   # the cell's drift removed
                b = block_of[i - n_settle]
                cell_area = lx * ly / n_bins
                for name, w in (("mass", m), ("momentum", m * vx),
                                ("sxx", -s[:, 0] / cell_area), ("syy", -s[:, 1] / cell_area),
                                ("sxy", -s[:, 3] / cell_area),
                                ("grain_area", m / cell_area)):
                    acc[name][b] += np.bincount(k, weights=w, minlength=n_bins)
            now = time.perf_counter()
            if now - last > 15 or i == n_samples - 1:
                done = (i + 1) / n_samples
                self.progress(f"Kolmogorov mu_max = {c.mu_max:g}, P = {c.pressure:g}: "
                              f"{100 * done:.0f}% (t = {(i + 1) * c.sample_time:.0f}), "
                              f"{(now - t0) / done * (1 - done):.0f} s left")
                last = now
        counts = np.array([len(idx) for idx in per_block])[:, None]
        out = {"u": acc["momentum"] / np.maximum(acc["mass"], 1e-12),
               # LAMMPS' stress/atom is stress x area with tension positive: compression
               # positive here, as the chute's sigma_x, sigma_y
               "p_xx": acc["sxx"] / counts, "p_yy": acc["syy"] / counts,
               "tau": -acc["sxy"] / counts, "fraction": acc["grain_area"] / counts,
               "y": (np.arange(n_bins) + 0.5) / n_bins, "height": heights,
               "force_amplitude": f0, "wall_seconds": time.perf_counter() - t0,
               "compress_time": t_compress}
        return out

    def _stress_atom(self) -> np.ndarray:
        from lammps import LMP_STYLE_ATOM, LMP_TYPE_ARRAY
        a = self.lmp.numpy.extract_compute("sa", LMP_STYLE_ATOM, LMP_TYPE_ARRAY)
        return np.array(a[: self.cell.n_grains])
