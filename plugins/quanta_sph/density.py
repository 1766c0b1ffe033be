"""Density schemes.

A ``rate`` scheme contributes ``rate(m_b, rho_a, rho_b, vr, F)`` to d(rho_a)/dt for each
neighbour, where ``vr = v_ab . x_ab`` and ``F = (1/r) dW/dr``.  A ``sum`` scheme computes the
density in its own gather pass before the EOS.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange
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


@njit(parallel=True, cache=True)
def density_scaled_h(h, m, rho, kind, h0, h_over_dx, growth):
    hmax = 0.0
    for i in prange(h.shape[0]):
        if kind[i] == 0:
            hi = min(h_over_dx * np.sqrt(m[i] / rho[i]), growth * h0)
            h[i] = hi
            hmax = max(hmax, hi)
    return hmax


class DensityScaledParams(Params):
    max_growth: float = Field(3.0, ge=1.0, description="h never exceeds this multiple of the initial h (-): bounds the cell size")


class DensityScaledH(Component):
    """Smoothing-length evolution (Benz 1990): h_a = h_over_dx (m_a / rho_a)^(1/2) in 2D, updated every
    step after the density; a pair interacts with h_ab = (h_a + h_b) / 2. Wall particles keep h0."""

    role = "smoothing_length"
    name = "density_scaled"
    summary = "smoothing length tied to the density, h = eta (m/rho)^(1/2) (Benz 1990)"
    Params = DensityScaledParams
    examples = [{}]

    def update(self, h, m, rho, kind, h0, h_over_dx) -> float:
        """Set h of the fluid particles in place; returns the largest."""
        return float(density_scaled_h(h, m, rho, kind, h0, h_over_dx, self.params.max_growth))
