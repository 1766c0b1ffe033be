"""Density schemes.

A ``rate`` scheme contributes ``rate(m_b, rho_a, rho_b, vr, F)`` to d(rho_a)/dt for each
neighbour, where ``vr = v_ab . x_ab`` and ``F = (1/r) dW/dr``.  A ``sum`` scheme computes the
density in a density pass of its own before the EOS (a :class:`~quanta_sph.terms.GatherPass` of slot
``density``), as does the Shepard filter of the continuity scheme.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from pydantic import Field

from quanta.component import Component, Params

from .terms import GatherPass, PairTerm

#: the summation density's term: rho_a = sum_b m_b W_ab over a itself, its fluid and its in-sum wall neighbours
SUMMATION = PairTerm(
    "density.summation",
    None,
    None,
    adds=(("rho", "m_b * W"),),
    on=frozenset({"self", "fluid", "pressure_wall"}),
    order=10,
    passname="density_sum",
)
#: the Shepard filter's weight: sum_b V_b W_ab over the same particles
SHEPARD_WEIGHT = PairTerm(
    "density.shepard_weight",
    None,
    None,
    adds=(("nrm", "vol_b * W"),),
    on=frozenset({"self", "fluid", "pressure_wall"}),
    order=11,
    passname="density_sum",
)


@njit(cache=True)
def summed(rho):
    return rho


@njit(cache=True)
def shepard(rho, nrm):
    return rho / nrm


@njit(cache=True)
def continuity_rate(m_b, rho_a, rho_b, vr, F):
    return m_b * vr * F


class ContinuityParams(Params):
    shepard_every: int = Field(
        0,
        ge=0,
        description="every this many steps, re-normalise the density with the Shepard "
        "filter rho_a = sum m_b W_ab / sum (m_b/rho_b) W_ab (0: never)",
    )


class RateScheme(Component):
    """A density scheme of kind ``rate``: its pair term ``rate`` adds to d(rho_a)/dt against fluid and in-sum wall
    particles (and, for an evolving wall particle a, its fluid neighbours)."""

    role = "density"
    kind = "rate"

    def pair_terms(self) -> list[PairTerm]:
        return [
            PairTerm(
                f"density.{self.name}",
                type(self),
                "rate",
                returns=("dr",),
                adds=(("drho", "dr"),),
                on=frozenset({"fluid", "pressure_wall"}),
                order=20,
                passname="density_rate",
            )
        ]


class Continuity(RateScheme):
    """d(rho_a)/dt = sum_b m_b v_ab . grad_a W_ab (continuity equation), optionally re-normalised
    every ``shepard_every`` steps by the Shepard filter (Randles & Libersky 1996; Colagrossi &
    Landrini 2003)."""

    name = "continuity"
    summary = "continuity equation, optional periodic Shepard re-normalisation"
    Params = ContinuityParams
    examples = [{}, {"shepard_every": 5}]
    rate = staticmethod(continuity_rate)
    shepard = staticmethod(shepard)

    def passes(self) -> list[GatherPass]:
        """The Shepard filter (with ``shepard_every``): rho_a = sum m_b W_ab / sum V_b W_ab, a density pass."""
        if not self.params.shepard_every:
            return []
        return [
            GatherPass(
                "density_shepard",
                type(self),
                "shepard",
                sums=("rho", "nrm"),
                terms=(SUMMATION, SHEPARD_WEIGHT),
                fields=(("rho", "density (kg/m^3)"),),
                slot="density",
            )
        ]


@njit(cache=True)
def multiphase_continuity_rate(m_b, rho_a, rho_b, vr, F):
    return rho_a * m_b / rho_b * vr * F


class MultiphaseContinuity(RateScheme):
    """d(rho_a)/dt = rho_a sum_b V_b v_ab . grad_a W_ab, V_b = m_b / rho_b (Colagrossi & Landrini 2003):
    the velocity divergence weighted by the neighbours' volumes, so a light particle next to
    heavy ones sees the same divergence as inside its own fluid (the plain continuity sum would
    scale it by the heavy mass). No density filter: a Shepard sum would mix the fluids' densities."""

    name = "multiphase_continuity"
    summary = "continuity rho_a sum V_b v_ab . grad W, for density jumps (Colagrossi & Landrini 2003)"
    kind = "rate"
    rate = staticmethod(multiphase_continuity_rate)


class Summation(Component):
    """rho_a = sum_b m_b W_ab over fluid and in-pressure wall particles, the particle itself included.

    Fluid particles only; wall particles that take part in the pressure sums contribute and
    keep their own density (rho0 of their fluid).
    """

    role = "density"
    name = "summation"
    summary = "summation density rho = sum m_b W_ab"
    kind = "sum"
    summed = staticmethod(summed)

    def passes(self) -> list[GatherPass]:
        return [
            GatherPass(
                "density_sum",
                type(self),
                "summed",
                sums=("rho",),
                terms=(SUMMATION,),
                fields=(("rho", "density (kg/m^3)"),),
                slot="density",
            )
        ]


@njit(parallel=True, cache=True)
def density_scaled_h(h, m, rho, kind, h0, h_over_dx, growth):
    for i in prange(h.shape[0]):
        if kind[i] == 0:
            h[i] = min(h_over_dx * np.sqrt(m[i] / rho[i]), growth * h0)
    return _fluid_max_mean(h, kind)


@njit(cache=True)
def _fluid_max_mean(h, kind):
    """The largest and the mean h of the fluid particles, summed in order: the same bits on any number of threads."""
    hmax = 0.0
    hsum = 0.0
    n = 0
    for i in range(h.shape[0]):
        if kind[i] == 0:
            hmax = max(hmax, h[i])
            hsum += h[i]
            n += 1
    return hmax, hsum / max(n, 1)


class DensityScaledParams(Params):
    max_growth: float = Field(
        3.0, ge=1.0, description="h never exceeds this multiple of the initial h (-): bounds the cell size"
    )


class DensityScaledH(Component):
    """Smoothing-length evolution (Benz 1990): h_a = h_over_dx (m_a / rho_a)^(1/2) in 2D, updated every
    step after the density; a pair interacts with h_ab = (h_a + h_b) / 2. Wall particles keep h0."""

    role = "smoothing_length"
    name = "density_scaled"
    summary = "smoothing length tied to the density, h = eta (m/rho)^(1/2) (Benz 1990)"
    Params = DensityScaledParams
    examples = [{}]

    def update(self, h, m, rho, kind, h0, h_over_dx) -> tuple[float, float]:
        """Set h of the fluid particles in place; returns the largest and the mean (the cells follow the mean)."""
        hmax, hmean = density_scaled_h(h, m, rho, kind, h0, h_over_dx, self.params.max_growth)
        return float(hmax), float(hmean)


# ---- density diffusion (delta-SPH) -----------------------------------------------------


@njit(cache=True)
def delta_sph_term(rho_a, rho_b, drho_hydro, F, vol_b, h, c0_a, prm):
    return -2.0 * prm[0] * h * c0_a * (rho_b - rho_a - prm[1] * drho_hydro) * F * vol_b


class DeltaSPHParams(Params):
    delta: float = Field(0.1, gt=0, le=1.0, description="delta (-); 0.1 is the usual value")
    hydrostatic: bool = Field(
        True,
        description="diffuse only the departure from the hydrostatic density difference "
        "(rho_a / c_a^2) (g . x_ba), c_a the EOS's sound speed at rho_a (Fourtakas et al. 2019, who take "
        "rho0 / c0^2); without it a column at rest under gravity is diffused out of equilibrium",
    )


class DeltaSPH(Component):
    """Density diffusion (Molteni & Colagrossi 2009): d(rho_a)/dt += 2 delta h c0 sum_b (rho_b - rho_a - drho^H_ab)
    (x_ba . grad_a W_ab) / r^2 V_b, between fluid particles of the same fluid only (an interface is not
    diffused); drho^H_ab = (rho_a / c_a^2) g . x_ba is the hydrostatic part (Fourtakas et al. 2019 with the fluid's own
    compressibility at rho_a, c_a its EOS's sound speed there); c0 of the fluid."""

    role = "density_diffusion"
    name = "delta_sph"
    summary = "delta-SPH density diffusion (Molteni & Colagrossi 2009), same-fluid pairs, hydrostatic correction"
    Params = DeltaSPHParams
    examples = [{}, {"delta": 0.05, "hydrostatic": False}]
    requires = {"sph.density": "it adds to the continuity rate (density = continuity or multiphase_continuity)"}
    term = staticmethod(delta_sph_term)

    def prm(self) -> np.ndarray:
        return np.array([self.params.delta, 1.0 if self.params.hydrostatic else 0.0])

    def pair_terms(self) -> list[PairTerm]:
        return [
            PairTerm(
                "density_diffusion.delta_sph",
                type(self),
                "term",
                returns=("dd",),
                adds=(("drho", "dd"),),
                on=frozenset({"same_fluid"}),
                prm="diff_prm",
                order=10,
                passname="density_rate",
            )
        ]
