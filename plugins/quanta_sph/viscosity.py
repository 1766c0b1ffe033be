"""Viscosity terms.

A viscosity component provides
``accel(m_b, rho_a, rho_b, mu_a, mu_b, cs_a, cs_b, rx, ry, r2, F, vsx, vsy, h, prm)`` returning the
acceleration (ax, ay) of particle a due to neighbour b, with ``(rx, ry) = x_a - x_b``,
``r2 = |x_ab|^2``, ``(vsx, vsy) = v_a - v_b`` (a wall: v_a minus the velocity the wall shows),
``F = (1/r) dW/dr``, mu the dynamic viscosity (Pa s) and cs the sound speeds (m/s; only filled in when the
component sets ``needs_sound_speed = True``, else 0), and ``prm()`` its float64 parameter row. That is its
pair term (:mod:`quanta_sph.terms`): it returns (fvx, fvy), which the energy equation's viscous heating reads.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from pydantic import Field

from quanta.component import Component, Params

from .terms import DIVERGENCE, PairTerm


class Viscosity(Component):
    """Its pair term is ``accel``, against fluid, wall and carried boundary particles."""

    role = "viscosity"

    def pair_terms(self) -> list[PairTerm]:
        return [self.accel_term("accel", f"viscosity.{self.name}", {"fluid", "wall", "carried"})]

    def accel_term(self, attr: str, name: str, on) -> PairTerm:
        """The pair term of the acceleration function ``attr``, between a and the neighbour classes ``on``."""
        return PairTerm(
            name,
            type(self),
            attr,
            returns=("fvx", "fvy"),
            adds=(("acc.x", "fvx"), ("acc.y", "fvy")),
            on=frozenset(on),
            prm="visc_prm",
            order=60,
        )


@njit(cache=True)
def laminar_accel(m_b, rho_a, rho_b, mu_a, mu_b, cs_a, cs_b, rx, ry, r2, F, vsx, vsy, h, prm):
    fac = m_b * (mu_a + mu_b) * r2 * F / (rho_a * rho_b * (r2 + prm[0] * h * h))
    return fac * vsx, fac * vsy


class LaminarParams(Params):
    eta: float = Field(0.1, gt=0, lt=1, description="regularisation eta / h in r^2 + eta^2 (-)")


class Laminar(Viscosity):
    """Morris, Fox & Zhu (1997): a_a += sum_b m_b (mu_a + mu_b) x_ab.grad W / (rho_a rho_b (r^2 + eta^2)) v_ab."""

    name = "laminar"
    summary = "laminar viscosity (Morris, Fox & Zhu 1997)"
    Params = LaminarParams
    accel = staticmethod(laminar_accel)

    def prm(self) -> np.ndarray:
        return np.array([self.params.eta**2])


@njit(cache=True)
def artificial_accel(m_b, rho_a, rho_b, mu_a, mu_b, cs_a, cs_b, rx, ry, r2, F, vsx, vsy, h, prm):
    vr = vsx * rx + vsy * ry
    if vr >= 0.0:
        return 0.0, 0.0
    mu = h * vr / (r2 + prm[2] * h * h)
    pi_ab = (-prm[0] * 0.5 * (cs_a + cs_b) * mu + prm[1] * mu * mu) / (0.5 * (rho_a + rho_b))
    f = -m_b * pi_ab * F
    return f * rx, f * ry


class ArtificialParams(Params):
    alpha: float = Field(1.0, ge=0, description="linear (bulk) coefficient (-); 1 for shocks, 0.01-0.1 for liquids")
    beta: float = Field(
        2.0, ge=0, description="quadratic (von Neumann-Richtmyer) coefficient (-); 2 for shocks, 0 for liquids"
    )
    eta: float = Field(0.1, gt=0, lt=1, description="regularisation eta / h (-)")


class Artificial(Viscosity):
    """Monaghan & Gingold (1983): Pi_ab = (-alpha c_ab mu_ab + beta mu_ab^2) / rho_ab for approaching pairs,
    mu_ab = h v_ab . x_ab / (r^2 + eta^2); a_a -= sum_b m_b Pi_ab grad_a W_ab."""

    name = "artificial"
    summary = "artificial viscosity (Monaghan & Gingold 1983)"
    Params = ArtificialParams
    examples = [{}, {"alpha": 0.05, "beta": 0.0}]
    needs_sound_speed = True
    uses_nu = False
    accel = staticmethod(artificial_accel)

    def prm(self) -> np.ndarray:
        p = self.params
        return np.array([p.alpha, p.beta, p.eta**2])


@njit(cache=True)
def switch_alpha(divv, cs, h, prm):
    """A particle's alpha: alpha_min + (alpha_max - alpha_min) s / (1 + s), s = max(-div v, 0) h / (ell c)."""
    s = max(-divv, 0.0) * h / (prm[3] * cs + 1e-300)  # cs = 0 (no pressure): alpha_max where compressed
    return prm[4] + (prm[0] - prm[4]) * s / (1.0 + s)


@njit(cache=True)
def switched_accel(m_b, rho_a, rho_b, cs_a, cs_b, rx, ry, r2, F, vsx, vsy, h, divv_a, divv_b, prm):
    vr = vsx * rx + vsy * ry
    if vr >= 0.0:
        return 0.0, 0.0
    alpha = max(switch_alpha(divv_a, cs_a, h, prm), switch_alpha(divv_b, cs_b, h, prm))
    mu = h * vr / (r2 + prm[2] * h * h)
    pi_ab = alpha / prm[0] * (-prm[0] * 0.5 * (cs_a + cs_b) * mu + prm[1] * mu * mu) / (0.5 * (rho_a + rho_b))
    f = -m_b * pi_ab * F
    return f * rx, f * ry


class SwitchedParams(Params):
    alpha_max: float = Field(1.0, gt=0, description="alpha in a shock (-)")
    alpha_min: float = Field(0.1, ge=0, description="alpha away from compression (-)")
    beta_over_alpha: float = Field(2.0, ge=0, description="beta / alpha (-): 2 as Monaghan & Gingold's alpha 1, beta 2")
    ell: float = Field(0.1, gt=0, description="decay rate of alpha in sound crossings of h, tau = h / (ell c) (-)")
    eta: float = Field(0.1, gt=0, lt=1, description="regularisation eta / h (-)")


class SwitchedArtificial(Viscosity):
    """Artificial viscosity with a compression switch: between fluid particles, Pi_ab of ``artificial`` with
    alpha_ab = max(alpha_a, alpha_b) and beta_ab = (beta / alpha) alpha_ab, each particle's alpha the steady
    state of Morris & Monaghan's (1997) source and decay, alpha = alpha_min + (alpha_max - alpha_min) s / (1 + s),
    s = max(-div v, 0) h / (ell c), div v of the previous evaluation over fluid neighbours. Against wall and
    carried boundary particles alpha_max: the divergence does not see them, and a gas that hits a wall with
    alpha_min passes through it (the impulsive start of the supersonic cylinder)."""

    name = "artificial_switch"
    summary = "artificial viscosity with a compression switch (after Morris & Monaghan 1997)"
    Params = SwitchedParams
    examples = [{}]
    needs_sound_speed = True
    needs_divergence = True
    uses_nu = False
    accel = staticmethod(switched_accel)
    wall_accel = staticmethod(artificial_accel)

    def prm(self) -> np.ndarray:
        p = self.params
        return np.array([p.alpha_max, p.beta_over_alpha * p.alpha_max, p.eta**2, p.ell, p.alpha_min])

    def pair_terms(self) -> list[PairTerm]:
        return [
            self.accel_term("accel", f"viscosity.{self.name}", {"fluid"}),
            self.accel_term("wall_accel", f"viscosity.{self.name}.walls", {"wall", "carried"}),
            DIVERGENCE,
        ]


# ---- XSPH velocity correction (Monaghan 1992) -----------------------------------------


@njit(cache=True)
def xsph_term(m_b, rho_a, rho_b, W, prm):
    """Weight of (v_b - v_a) in dv_a = eps sum_b m_b / rho_ab (v_b - v_a) W_ab."""
    return prm[0] * m_b * W / (0.5 * (rho_a + rho_b))


class XSPHParams(Params):
    epsilon: float = Field(0.5, ge=0, le=1, description="XSPH coefficient (-); 0.5 in Monaghan (1992)")


class XSPH(Component):
    """XSPH (Monaghan 1992): particles move with v_a + eps sum_b m_b / rho_ab (v_b - v_a) W_ab;
    the momentum equation keeps v_a. Fluid neighbours only."""

    role = "velocity_correction"
    name = "xsph"
    summary = "XSPH velocity correction for the particle drift (Monaghan 1992)"
    Params = XSPHParams
    examples = [{}, {"epsilon": 0.1}]
    term = staticmethod(xsph_term)

    def prm(self) -> np.ndarray:
        return np.array([self.params.epsilon])

    def pair_terms(self) -> list[PairTerm]:
        return [
            PairTerm(
                "velocity_correction.xsph",
                type(self),
                "term",
                returns=("wx",),
                adds=(("xsph.x", "-(wx * vx)"), ("xsph.y", "-(wx * vy)")),
                prm="xsph_prm",
                order=40,
            )
        ]


# ---- particle shifting (Sun et al. 2017 style, with the tensile-instability term) ------


@njit(cache=True)
def shift_weight(m_b, rho_b, W, prm):
    """V_b (1 + R (W_ab / W(dx))^n): the weight of grad W_ab in the concentration gradient."""
    q = W * prm[3]
    return m_b / rho_b * (1.0 + prm[1] * q ** prm[2])


@njit(cache=True)
def shift_step(gx, gy, h, prm):
    """dr = -coefficient h^2 grad C, capped at max_shift h."""
    dx = -prm[0] * h * h * gx
    dy = -prm[0] * h * h * gy
    s = math.sqrt(dx * dx + dy * dy)
    cap = prm[4] * h
    if s > cap:
        return dx * cap / s, dy * cap / s
    return dx, dy


class ShiftingParams(Params):
    coefficient: float = Field(
        0.1, gt=0, le=2, description="C in dr = -C h^2 grad(concentration) per step (-); Sun et al. (2017) use 4 CFL Ma"
    )
    R: float = Field(0.2, ge=0, description="tensile-instability coefficient (-)")
    n: float = Field(4.0, gt=0, description="tensile-instability exponent (-)")
    max_shift: float = Field(0.05, gt=0, le=0.5, description="largest shift per step, over h (-)")
    in_continuity: bool = Field(
        False,
        description="the shift enters the continuity equation: d(rho_a)/dt reads the velocities the particles moved "
        "with, v + dr / dt, so the density follows the particles' spacing as the shift changes it (without: a flow "
        "through an open channel loses or gains particles while its density stays, the Turek-Hron channel 4 % by "
        "t = 5 s; docs/components/shifting-shifting.md)",
    )


class Shifting(Component):
    """Particle shifting: after each drift, x_a += dr_a with dr_a = -C h^2 sum_b V_b (1 + R (W_ab/W(dx))^n) grad_a W_ab
    over fluid and in-pressure wall particles (Lind et al. 2012; Sun et al. 2017). For flows without free surfaces."""

    role = "shifting"
    name = "shifting"
    summary = "particle shifting against clumping and voids (Lind et al. 2012; Sun et al. 2017)"
    Params = ShiftingParams
    examples = [{}, {"in_continuity": True}]
    weight = staticmethod(shift_weight)
    step = staticmethod(shift_step)

    def prm(self, dx: float, w_dx: float):
        p = self.params
        return np.array([p.coefficient, p.R, p.n, 1.0 / w_dx, p.max_shift])

    def pair_terms(self) -> list[PairTerm]:
        return [
            PairTerm(
                "shifting.shifting",
                type(self),
                "weight",
                returns=("gs",),
                adds=(("shift.x", "gs * F * rx"), ("shift.y", "gs * F * ry")),
                on=frozenset({"fluid", "pressure_wall", "carried"}),
                prm="shift_prm",
                order=50,
            )
        ]
