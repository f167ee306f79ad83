"""Coarse-graining kernels phi(s) of the profile stage (Goldhirsch 2010): their pdf and
cdf, the line integral that spreads a contact along its branch vector, and the area of
disks inside a strip (the experiment's box concentration)."""
from __future__ import annotations

import math

import numpy as np
from scipy import special


def kernel_pdf(s, kind: str, width: float):
    """phi(s): a Gaussian of sd `width` or Lucy's quartic of radius `width`, unit area."""
    s = np.asarray(s, float)
    if kind == "gaussian":
        return np.exp(-0.5 * (s / width) ** 2) / (math.sqrt(2 * math.pi) * width)
    if kind == "lucy":
        x = np.minimum(np.abs(s) / width, 1.0)
        return 1.25 / width * (1 + 3 * x) * (1 - x) ** 3
    raise ValueError(f"profile.kernel must be 'gaussian' or 'lucy', got {kind!r}")


def kernel_cdf(s, kind: str, width: float):
    """int_-inf^s phi: the kernel's mass below s (for line integrals and the walls)."""
    s = np.asarray(s, float)
    if kind == "gaussian":
        return 0.5 * (1.0 + special.erf(s / (math.sqrt(2) * width)))
    if kind == "lucy":
        x = np.minimum(np.abs(s) / width, 1.0)
        F = x - 2 * x ** 3 + 2 * x ** 4 - 0.6 * x ** 5
        return 0.5 + np.sign(s) * 1.25 * F
    raise ValueError(f"profile.kernel must be 'gaussian' or 'lucy', got {kind!r}")


def line_kernel(yg, y_a, l_y, kind, width):
    """int_0^1 phi(y - y_a + s l_y) ds for every grid point (rows) and segment (columns)."""
    d0 = yg[:, None] - y_a[None, :]
    ly = l_y[None, :]
    small = np.abs(ly) < 1e-6
    safe = np.where(small, 1.0, ly)
    integ = (kernel_cdf(d0 + ly, kind, width) - kernel_cdf(d0, kind, width)) / safe
    return np.where(small, kernel_pdf(d0 + 0.5 * ly, kind, width), integ)


def disk_strip_area(yc, r, y1, y2):
    """Area of disks (centres yc, radii r) between the lines y = y1 and y = y2 (y1 < y2)."""
    def below(t):  # area of a disk below the line y = yc + t
        t = np.clip(t, -r, r)
        return r * r * (np.arcsin(t / r) + math.pi / 2) + t * np.sqrt(np.maximum(r * r - t * t, 0))
    return below(y2 - yc) - below(y1 - yc)
