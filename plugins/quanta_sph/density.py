"""Density schemes.

A ``rate`` scheme contributes ``rate(m_b, rho_a, rho_b, vr, F)`` to d(rho_a)/dt for each
neighbour, where ``vr = v_ab . x_ab`` and ``F = (1/r) dW/dr``.  A ``sum`` scheme computes the
density in its own gather pass before the EOS.
"""
from __future__ import annotations

from numba import njit
from pydantic import Field

from quanta.component import Component, Params


@njit(cache=True, fastmath=True)
def continuity_rate(m_b, rho_a, rho_b, vr, F):
    return m_b * vr * F


class ContinuityParams(Params):
    shepard_every: int = Field(0, ge=0, description="every this many steps, re-normalise the density with the Shepard "
                                                    "filter rho_a = sum m_b W_ab / sum (m_b/rho_b) W_ab (0: never)")


class Continuity(Component):
    """d(rho_a)/dt = sum_b m_b v_ab . grad_a W_ab (continuity equation), optionally re-normalised
    every ``shepard_every`` steps by the Shepard filter (Randles & Libersky 1996; Colagrossi &
    Landrini 2003)."""

    role = "density"
    name = "continuity"
    summary = "continuity equation, optional periodic Shepard re-normalisation"
    kind = "rate"
    Params = ContinuityParams
    examples = [{}, {"shepard_every": 5}]
    rate = staticmethod(continuity_rate)


class Summation(Component):
    """rho_a = sum_b m_b W_ab over fluid and in-pressure wall particles, the particle itself included.

    Fluid particles only; wall particles that take part in the pressure sums contribute and
    keep their own density (rho0 of their fluid).
    """

    role = "density"
    name = "summation"
    summary = "summation density rho = sum m_b W_ab"
    kind = "sum"
