"""Viscosity terms.

A viscosity component provides ``accel(m_b, rho_a, rho_b, mu_a, mu_b, r2, F, vx, vy, h, prm)``
returning the acceleration (ax, ay) of particle a due to neighbour b, with
``v = v_a - v_b``, ``r2 = |x_ab|^2``, ``F = (1/r) dW/dr``, mu the dynamic viscosity (Pa s).
"""
from __future__ import annotations

import numpy as np
from numba import njit
from pydantic import Field

from quanta.component import Component, Params


@njit(cache=True, fastmath=True)
def laminar_accel(m_b, rho_a, rho_b, mu_a, mu_b, r2, F, vx, vy, h, prm):
    fac = m_b * (mu_a + mu_b) * r2 * F / (rho_a * rho_b * (r2 + prm[0] * h * h))
    return fac * vx, fac * vy


class LaminarParams(Params):
    eta: float = Field(0.1, gt=0, lt=1, description="regularisation eta / h in r^2 + eta^2 (-)")


class Laminar(Component):
    """Morris, Fox & Zhu (1997): a_a += sum_b m_b (mu_a + mu_b) x_ab.grad W / (rho_a rho_b (r^2 + eta^2)) v_ab."""

    role = "viscosity"
    name = "laminar"
    summary = "laminar viscosity (Morris, Fox & Zhu 1997)"
    Params = LaminarParams
    accel = staticmethod(laminar_accel)

    def prm(self) -> np.ndarray:
        return np.array([self.params.eta**2])
