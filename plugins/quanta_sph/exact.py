"""Exact solutions used to validate the SPH components."""
from __future__ import annotations

import numpy as np


def poiseuille_startup(y, t, force: float, gap: float, nu: float, terms: int = 400):
    """Start-up plane Poiseuille flow between plates at y = 0 and y = ``gap``.

    Fluid at rest at t = 0, driven by a body force ``force`` per unit mass (m/s^2)
    along x; kinematic viscosity ``nu`` (m^2/s).  Morris, Fox & Zhu (1997) eq. 21,
    with the sign misprint corrected:

        u(y, t) = F y (L - y) / (2 nu)
                  - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi y / L) exp(-(2n+1)^2 pi^2 nu t / L^2)

    Returns u (m/s), shaped like ``y``.
    """
    y = np.asarray(y, dtype=float)
    L = gap
    u = force * y * (L - y) / (2.0 * nu)
    for n in range(terms):
        k = 2 * n + 1
        decay = np.exp(-(k**2) * np.pi**2 * nu * t / L**2)
        if decay < 1e-300:
            break
        u = u - 4.0 * force * L**2 / (nu * np.pi**3 * k**3) * np.sin(k * np.pi * y / L) * decay
    return u


def relative_l2(u, u_ref) -> float:
    """sqrt(sum (u - u_ref)^2 / sum u_ref^2)."""
    u = np.asarray(u, float)
    u_ref = np.asarray(u_ref, float)
    return float(np.sqrt(np.sum((u - u_ref) ** 2) / np.sum(u_ref**2)))
