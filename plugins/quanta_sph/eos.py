"""Equations of state for weakly compressible SPH.

An EOS component turns its parameters and a fluid's reference density into a
float64 parameter row (``material_params(rho0)``), used by three ``@njit`` scalar
functions: ``pressure(rho, prm)``, ``sound_speed(rho, prm)`` and the inverse
``density(p, prm)``.  ``prm[0]`` is always rho0 and ``prm[1]`` the reference sound
speed c0.  NumPy reference versions (``*_ref``) are the test oracle.
"""
from __future__ import annotations

import numpy as np
from numba import njit
from pydantic import Field

from quanta.component import Component, Params


class EOS(Component):
    role = "eos"

    def material_params(self, rho0: float) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def c0(self, rho0: float) -> float:
        return float(self.material_params(rho0)[1])


# ---- Tait (Monaghan 1994) -------------------------------------------------------------
# prm = [rho0, c0, gamma, B, p_b],  B = rho0 c0^2 / gamma


@njit(cache=True, fastmath=True)
def tait_pressure(rho, prm):
    return prm[3] * ((rho / prm[0]) ** prm[2] - 1.0) + prm[4]


@njit(cache=True, fastmath=True)
def tait_sound_speed(rho, prm):
    return prm[1] * (rho / prm[0]) ** (0.5 * (prm[2] - 1.0))


@njit(cache=True, fastmath=True)
def tait_density(p, prm):
    return prm[0] * ((p - prm[4]) / prm[3] + 1.0) ** (1.0 / prm[2])


class TaitParams(Params):
    c0: float = Field(gt=0, description="reference sound speed (m/s); choose about 10x the largest flow speed")
    gamma: float = Field(7.0, gt=1, description="polytropic exponent (-)")
    background_pressure: float = Field(0.0, description="p_b added to the pressure (Pa)")


class Tait(EOS):
    """p = B ((rho/rho0)^gamma - 1) + p_b, B = rho0 c0^2 / gamma (Monaghan 1994)."""

    name = "tait"
    summary = "Tait weakly compressible EOS, gamma = 7 (Monaghan 1994)"
    Params = TaitParams
    examples = [{"c0": 10.0}, {"c0": 1.5, "gamma": 7.0, "background_pressure": 100.0}, {"c0": 340.0, "gamma": 1.4}]
    pressure = staticmethod(tait_pressure)
    sound_speed = staticmethod(tait_sound_speed)
    density = staticmethod(tait_density)

    def material_params(self, rho0):
        p = self.params
        return np.array([rho0, p.c0, p.gamma, rho0 * p.c0**2 / p.gamma, p.background_pressure])

    @staticmethod
    def pressure_ref(rho, prm):
        return prm[3] * ((np.asarray(rho) / prm[0]) ** prm[2] - 1.0) + prm[4]


# ---- linear (Morris, Fox & Zhu 1997) ---------------------------------------------------
# prm = [rho0, c0, p_b]


@njit(cache=True, fastmath=True)
def linear_pressure(rho, prm):
    return prm[1] * prm[1] * (rho - prm[0]) + prm[2]


@njit(cache=True, fastmath=True)
def linear_sound_speed(rho, prm):
    return prm[1]


@njit(cache=True, fastmath=True)
def linear_density(p, prm):
    return prm[0] + (p - prm[2]) / (prm[1] * prm[1])


class LinearParams(Params):
    c0: float = Field(gt=0, description="sound speed (m/s); choose about 10x the largest flow speed")
    background_pressure: float = Field(0.0, description="p_b (Pa): p = c0^2 (rho - rho0) + p_b")
    absolute: bool = Field(False, description="Morris' p = c0^2 rho form (sets p_b = c0^2 rho0; then background_pressure must be 0)")


class Linear(EOS):
    """p = c0^2 (rho - rho0) + p_b, or p = c0^2 rho with ``absolute = true`` (Morris et al. 1997)."""

    name = "linear"
    summary = "linear weakly compressible EOS, p = c^2 (rho - rho0) + p_b (Morris 1997)"
    Params = LinearParams
    examples = [{"c0": 10.0}, {"c0": 2.0, "absolute": True}, {"c0": 1.0e-3, "background_pressure": -5.0}]
    pressure = staticmethod(linear_pressure)
    sound_speed = staticmethod(linear_sound_speed)
    density = staticmethod(linear_density)

    def material_params(self, rho0):
        p = self.params
        pb = p.c0**2 * rho0 if p.absolute else p.background_pressure
        return np.array([rho0, p.c0, pb])

    @staticmethod
    def pressure_ref(rho, prm):
        return prm[1] ** 2 * (np.asarray(rho) - prm[0]) + prm[2]
