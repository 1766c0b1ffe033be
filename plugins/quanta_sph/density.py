"""Density schemes.

A ``rate`` scheme contributes ``rate(m_b, rho_a, rho_b, vr, F)`` to d(rho_a)/dt
for each neighbour, where ``vr = v_ab . x_ab`` and ``F = (1/r) dW/dr``.
"""
from __future__ import annotations

from numba import njit
from pydantic import Field

from quanta.component import Component, Params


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


class SummationParams(Params):
    shepard: bool = Field(True, description="divide by sum_b (m_b/rho_b) W_ab (Shepard / Randles-Libersky normalisation)")


class Summation(Component):
    """rho_a = sum_b m_b W_ab (self included), normalised by sum_b (m_b/rho_b) W_ab when ``shepard``.

    Fluid particles only; wall particles that take part in the pressure sums contribute and
    keep their own density (rho0 of their fluid).
    """

    role = "density"
    name = "summation"
    summary = "summation density with Shepard normalisation (Randles & Libersky)"
    kind = "sum"
    Params = SummationParams
    examples = [{"shepard": True}, {"shepard": False}]
