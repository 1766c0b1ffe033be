"""Density schemes.

A ``rate`` scheme contributes ``rate(m_b, rho_a, rho_b, vr, F)`` to d(rho_a)/dt
for each neighbour, where ``vr = v_ab . x_ab`` and ``F = (1/r) dW/dr``.
"""
from __future__ import annotations

from numba import njit

from quanta.component import Component


@njit(cache=True, fastmath=True)
def continuity_rate(m_b, rho_a, rho_b, vr, F):
    return m_b * vr * F


class Continuity(Component):
    """d(rho_a)/dt = sum_b m_b v_ab . grad_a W_ab (continuity equation)."""

    role = "density"
    name = "continuity"
    summary = "continuity equation d(rho)/dt = sum m_b v_ab . grad W_ab"
    kind = "rate"
    rate = staticmethod(continuity_rate)
