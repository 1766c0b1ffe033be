"""Wall models: how boundary particles act on fluid particles.

A wall component declares

* ``in_pressure``: the wall particles take part in the fluid's continuity and
  pressure-gradient sums, and their own density evolves by the continuity equation
  (pressure from the fluid's EOS);
* ``needs_geometry``: the wall particles carry the wall normal ``n`` (pointing into
  the fluid) and their distance ``d`` behind the wall surface;
* ``velocity(vxa, vya, vxb, vyb, nx, ny, d_b, rx, ry, prm)`` (``@njit``): the velocity
  the wall particle b shows fluid particle a in the viscous term;
* ``force(rx, ry, r, h, prm)`` (``@njit``, only where ``has_force``): an extra
  acceleration of a;
* ``set_params(info)``: its float64 parameter row, from its parameters and the scene
  (``info``: spacing, c0, rho0 of the fluid it bounds, h);
* ``extrapolates``: instead of evolving, the wall particles' pressure, density and velocity
  are extrapolated from their fluid neighbours every step (then ``velocity`` receives the
  extrapolated velocity as the wall particle's); such a model declares how in ``passes()``:
  exactly one :class:`~quanta_sph.terms.GatherPass` of slot ``walls`` (its sums and its finish;
  Adami's and the carried particles' below), and its parameter row begins with its clamp flag.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numba import njit
from pydantic import Field

from quanta.component import Component, Params

from .terms import GatherPass, PairTerm


class WallModel(Component):
    role = "wall"
    in_pressure: ClassVar[bool] = False
    needs_geometry: ClassVar[bool] = False
    has_force: ClassVar[bool] = False
    #: pressure, density and velocity extrapolated from the fluid each step (instead of evolved)
    extrapolates: ClassVar[bool] = False

    def set_params(self, info: dict) -> np.ndarray:
        return np.zeros(1)

    def passes(self) -> list[GatherPass]:
        """An extrapolating model's state pass (slot ``walls``: :class:`~quanta_sph.terms.GatherPass`)."""
        return []

    def pair_terms(self) -> list[PairTerm]:
        """Its own pair terms, between a fluid particle and this wall's particles: ``force`` where it has one
        (its parameter row is the wall set's, ``set_params``)."""
        if not self.has_force:
            return []
        return [
            PairTerm(
                f"wall.{self.name}.force",
                type(self),
                "force",
                returns=("fwx", "fwy"),
                adds=(("acc.x", "fwx"), ("acc.y", "fwy")),
                on=frozenset({"wall"}),
                prm="set_prm[setx[ib]]",
                order=80,
            )
        ]


# ---- Morris, Fox & Zhu (1997): fictitious no-slip velocity --------------------------


@njit(cache=True)
def morris_velocity(vxa, vya, vxb, vyb, nx, ny, d_b, rx, ry, prm):
    d_a = rx * nx + ry * ny - d_b  # distance of a from the wall surface
    beta = prm[0]
    if d_a > 1e-12 * d_b:
        beta = min(prm[0], 1.0 + d_b / d_a)
    # v_a - v_b_eff = beta (v_a - v_wall)
    return vxa - beta * (vxa - vxb), vya - beta * (vya - vyb)


class MorrisParams(Params):
    beta_max: float = Field(
        10.0,
        ge=1.0,
        description="cap on 1 + d_b/d_a, the velocity extrapolation factor (-); Morris et al. used 1.5 (see docs)",
    )


class MorrisWall(WallModel):
    """Boundary particles with fictitious velocities v_b = v_w - (d_b/d_a)(v_a - v_w), no slip (Morris et al. 1997)."""

    name = "morris"
    summary = "no-slip boundary particles with fictitious velocity (Morris, Fox & Zhu 1997)"
    Params = MorrisParams
    requires = {"sph.viscosity": "the fictitious wall velocity acts only through the viscous term"}
    in_pressure = True
    needs_geometry = True
    velocity = staticmethod(morris_velocity)

    def set_params(self, info):
        return np.array([self.params.beta_max])


# ---- Monaghan (1994): repulsive boundary particles ---------------------------------


@njit(cache=True)
def repulsive_velocity(vxa, vya, vxb, vyb, nx, ny, d_b, rx, ry, prm):
    if prm[4] > 0.5:  # no slip: the wall's own velocity
        return vxb, vyb
    return vxa, vya  # no viscous interaction


@njit(cache=True)
def repulsive_force(rx, ry, r, h, prm):
    r0 = prm[1]
    if r >= r0:
        return 0.0, 0.0
    s = r0 / r
    f = prm[0] * (s ** prm[2] - s ** prm[3]) / (r * r)
    return f * rx, f * ry


class RepulsiveParams(Params):
    strength: float | None = Field(
        None, gt=0, description="D (m^2/s^2); default c0^2 of the fluid (the scale of its pressure over density)"
    )
    cutoff: float | None = Field(
        None, gt=0, description="r0 (m): the force acts for r < r0; default the particle spacing"
    )
    p1: float = Field(12.0, gt=0, description="repulsive exponent (-)")
    p2: float = Field(4.0, gt=0, description="attractive exponent (-), p2 < p1")
    no_slip: bool = Field(True, description="viscous interaction with the wall's velocity (no slip)")


class RepulsiveWall(WallModel):
    """Lennard-Jones-like repulsion f = D ((r0/r)^p1 - (r0/r)^p2) x_ab / r^2 for r < r0 (Monaghan 1994)."""

    name = "repulsive"
    summary = "repulsive boundary particles (Monaghan 1994)"
    Params = RepulsiveParams
    has_force = True
    velocity = staticmethod(repulsive_velocity)
    force = staticmethod(repulsive_force)

    def set_params(self, info):
        p = self.params
        D = p.strength if p.strength is not None else info["c0"] ** 2
        r0 = p.cutoff if p.cutoff is not None else info["spacing"]
        return np.array([D, r0, p.p1, p.p2, 1.0 if p.no_slip else 0.0])


# ---- free slip ---------------------------------------------------------------------------


@njit(cache=True)
def free_slip_velocity(vxa, vya, vxb, vyb, nx, ny, d_b, rx, ry, prm):
    """The wall shows the fluid particle its own tangential velocity and the wall's normal one:
    no shear stress, no flow through the wall."""
    vn_a = vxa * nx + vya * ny
    vn_w = vxb * nx + vyb * ny
    return vxa + (vn_w - vn_a) * nx, vya + (vn_w - vn_a) * ny


class FreeSlipParams(Params):
    pass


class FreeSlipWall(WallModel):
    """Boundary particles that take part in the pressure sums like ``morris`` walls but exert no
    shear: in the viscous term they mirror the fluid particle's tangential velocity."""

    name = "free_slip"
    summary = "free-slip boundary particles (no shear stress)"
    Params = FreeSlipParams
    in_pressure = True
    needs_geometry = True
    velocity = staticmethod(free_slip_velocity)


# ---- Adami, Hu & Adams (2012): generalised wall boundary condition ----------------------


@njit(cache=True)
def adami_velocity(vxa, vya, vxb, vyb, nx, ny, d_b, rx, ry, prm):
    return vxb, vyb  # the extrapolated no-slip velocity 2 v_w - <v_f>


def _sum(name: str, expr: str, order: float) -> PairTerm:
    return PairTerm(
        f"wall.extrapolation.{name}",
        None,
        None,
        adds=((name, expr),),
        on=frozenset({"fluid"}),
        order=order,
        passname="wall_state",
    )


#: the sums a wall particle a of an extrapolating model takes over its fluid neighbours b (Adami 2012)
EXTRAPOLATION = tuple(
    _sum(n, e, 10 + i)
    for i, (n, e) in enumerate(
        (
            ("w", "W"),
            ("p", "p_b * W"),
            ("rx", "rho_b * rx * W"),
            ("ry", "rho_b * ry * W"),
            ("vx", "vx_b * W"),
            ("vy", "vy_b * W"),
        )
    )
)
#: ... and, for boundary particles in a gas, the energy around them
ENERGY_SUM = _sum("e", "e_b * W", 16)
#: ... and the fluid's own acceleration, sum rho_f a_f . (x_w - x_f) W (the pressure gradient of a fluid that slides)
FLUID_ACCELERATION_SUM = _sum("ra", "rho_b * (ax_b * rx + ay_b * ry) * W", 17)


@njit(cache=True)
def adami_state(w, p, rx, ry, vx, vy, vx_a, vy_a, gx_a, gy_a):
    """p_w = (sum p_f W + g . sum rho_f r_wf W) / sum W and the no-slip velocity 2 v_w - sum v_f W / sum W."""
    if w > 0.0:
        return True, (p + gx_a * rx + gy_a * ry) / w, 2.0 * vx_a - vx / w, 2.0 * vy_a - vy / w, 0.0
    return False, 0.0, vx_a, vy_a, 0.0


class AdamiParams(Params):
    clamp_negative: bool = Field(
        True,
        description="keep the wall pressure at or above the EOS reference pressure (no suction near free surfaces)",
    )


class AdamiWall(WallModel):
    """Generalised wall (Adami, Hu & Adams 2012): wall particles get p_w = (sum p_f W + g . sum rho_f r_wf W) / sum W,
    rho_w = rho(p_w) and, for the viscous term, the no-slip velocity 2 v_w - sum v_f W / sum W, from their fluid
    neighbours every step; balances hydrostatic pressure without penetration."""

    name = "adami"
    summary = "generalised wall boundary condition with extrapolated pressure (Adami, Hu & Adams 2012)"
    Params = AdamiParams
    in_pressure = True
    extrapolates = True
    examples = [{}, {"clamp_negative": False}]
    velocity = staticmethod(adami_velocity)
    state = staticmethod(adami_state)

    def set_params(self, info):
        return np.array([1.0 if self.params.clamp_negative else 0.0])  # the clamp flag first (the walls pass reads it)

    def passes(self) -> list[GatherPass]:
        return [
            GatherPass(
                "wall_state",
                type(self),
                "state",
                sums=tuple(t.adds[0][0] for t in EXTRAPOLATION),
                terms=EXTRAPOLATION,
                fields=(),
                slot="walls",
            )
        ]


# ---- boundary particles carried by another phase's bodies (coupling laws) -------------------


@njit(cache=True)
def carried_slip(vxa, vya, vxb, vyb, wx, wy, ox, oy, rx, ry):
    """v_a minus the velocity a carried boundary particle b shows the viscous terms, for the pair (r = x_a - x_b):
    v_a - (wx, wy) (the state pass's velocity: body, no_slip, free_slip), or, where b carries its offset (ox, oy)
    from its body's centre of curvature (wall_velocity "normal"), the part of v_a - v_b along the body's normal at
    a, n = r + o: a fluid sliding round a curved body feels no viscous force from it, one moving into it does."""
    if ox == 0.0 and oy == 0.0:
        return vxa - wx, vya - wy
    nx = rx + ox
    ny = ry + oy
    vn = ((vxa - vxb) * nx + (vya - vyb) * ny) / (nx * nx + ny * ny)
    return vn * nx, vn * ny


@njit(cache=True)
def free_slip_state_velocity(vfx, vfy, rx, ry, vx_a, vy_a):
    """The fluid's mean velocity (vfx, vfy) around a boundary particle with its normal part replaced by the
    particle's own (vx_a, vy_a): the wall's outward normal is along -sum rho_f (x_w - x_f) W, where its fluid
    neighbours lie. Without a direction (fluid all round, as in a plate thinner than the support) the
    particle's own velocity."""
    nn = math.sqrt(rx * rx + ry * ry)
    if nn == 0.0:
        return vx_a, vy_a
    nx = -rx / nn
    ny = -ry / nn
    dn = (vfx - vx_a) * nx + (vfy - vy_a) * ny
    return vfx - dn * nx, vfy - dn * ny


@njit(cache=True)
def carried_state(w, p, rx, ry, vx, vy, e, ra, vx_a, vy_a, gx_a, gy_a, awx_a, awy_a, pvac_a, prm):
    """p_w = (sum p_f W + (g - a_w) . sum rho_f r_wf W) / sum W, or with prm[2] > 0.5 each fluid neighbour's own
    acceleration, (sum p_f W + g . sum rho_f r_wf W - sum rho_f a_f . r_wf W) / sum W, its pressure above the
    fluid's at zero density (``pvac_a``: 0 for a gas, p_b - B for Tait) within a factor 2 of the neighbours' mean
    sum p_f W / sum W above it; the velocity shown to viscous terms by prm[1]
    (:data:`quanta_sph.hosting.WALL_VELOCITIES`): 0 the particle's own, 1 the no-slip 2 v_w - <v_f>, 2 free slip
    (<v_f> with the particle's own normal part); the energy of the gas around it, sum e_f W / sum W."""
    if w > 0.0:
        if prm[2] > 0.5:  # within a factor 2 of the neighbours' mean: their accelerations spike where a shock hits
            # measured from the fluid's zero-density pressure, not from p = 0: a liquid's p is relative (a wake's
            # suction is p < 0) and a bound of p itself would set every suction to twice the mean
            pm = p / w - pvac_a
            pw = pvac_a + min(max((p + gx_a * rx + gy_a * ry - ra) / w - pvac_a, 0.5 * pm), 2.0 * pm)
        else:
            pw = (p + (gx_a - awx_a) * rx + (gy_a - awy_a) * ry) / w
        if prm[1] < 0.5:
            return True, pw, vx_a, vy_a, e / w
        if prm[1] < 1.5:
            return True, pw, 2.0 * vx_a - vx / w, 2.0 * vy_a - vy / w, e / w
        vsx, vsy = free_slip_state_velocity(vx / w, vy / w, rx, ry, vx_a, vy_a)
        return True, pw, vsx, vsy, e / w
    return False, 0.0, vx_a, vy_a, 0.0


class CarriedParams(Params):
    clamp_negative: bool = Field(False, description="keep the pressure at or above the EOS reference pressure")


class CarriedWall(AdamiWall):
    """Adami-type boundary particles that a coupling law places in the fluid and moves with a body of
    another phase (its ``"boundary_particles"`` capability, :mod:`quanta_sph.hosting`): pressure extrapolated with the body's acceleration,
    p_w = (sum p_f W + (g - a_w) . sum rho_f r_wf W) / sum W (or each fluid neighbour's own), the no-slip velocity
    2 v_w - <v_f> in viscous terms (or free slip, or the particle's own: the law's ``wall_velocity``), the pressure
    work and viscous work of the pair in the fluid's energy equation, and the pair force on the fluid
    kept apart (``a_carried``, applied over the next step) with its reaction gathered per boundary particle.
    Not a scene wall model: the SPH phase makes it for coupling laws with ``boundary_particles``."""

    name = "carried"
    summary = "boundary particles carried by a body of another phase (made by coupling laws)"
    Params = CarriedParams
    examples = [{}]
    #: its pair force on the fluid goes to a_carried, and its reaction is gathered (not a fixed wall's)
    carried: ClassVar[bool] = True
    state = staticmethod(carried_state)

    def passes(self) -> list[GatherPass]:
        terms = EXTRAPOLATION + (ENERGY_SUM, FLUID_ACCELERATION_SUM)
        return [
            GatherPass(
                "wall_state",
                type(self),
                "state",
                sums=tuple(t.adds[0][0] for t in terms),
                terms=terms,
                fields=(("e", "specific internal energy (J/kg)"),),
                slot="walls",
            )
        ]
