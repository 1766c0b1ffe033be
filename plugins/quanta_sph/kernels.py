"""SPH smoothing kernels (2D).

Each kernel component provides, for the hot loop, ``W(r, h)`` and
``F(r, h) = (1/r) dW/dr`` (so that grad_a W_ab = x_ab F), both ``@njit`` scalar
functions, and NumPy reference versions ``W_ref`` / ``dWdr_ref`` for the tests.
``support`` is the support radius over h.
"""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numba import njit

from quanta.component import Component


class Kernel(Component):
    role = "kernel"
    support: ClassVar[float] = 2.0

    @staticmethod
    def W_ref(r, h):  # pragma: no cover - abstract
        raise NotImplementedError

    @staticmethod
    def dWdr_ref(r, h):  # pragma: no cover - abstract
        raise NotImplementedError


_S2 = 10.0 / (7.0 * math.pi)


@njit(cache=True, fastmath=True)
def cubic_W(r, h):
    q = r / h
    s = _S2 / (h * h)
    if q < 1.0:
        return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return s * 0.25 * t * t * t
    return 0.0


@njit(cache=True, fastmath=True)
def cubic_F(r, h):
    q = r / h
    s = _S2 / (h * h * h * h)
    if q < 1.0:
        return s * (-3.0 + 2.25 * q)
    if q < 2.0:
        t = 2.0 - q
        return -s * 0.75 * t * t / q
    return 0.0


class CubicSpline(Kernel):
    """W4 cubic B-spline (Monaghan 1992); support radius 2h; 2D norm 10 / (7 pi h^2)."""

    name = "cubic_spline"
    summary = "W4 cubic spline (Monaghan 1992), support 2h"
    support = 2.0
    W = staticmethod(cubic_W)
    F = staticmethod(cubic_F)

    @staticmethod
    def W_ref(r, h):
        q = np.asarray(r, dtype=float) / h
        w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * np.clip(2 - q, 0, None) ** 3, 0.0))
        return _S2 / h**2 * w

    @staticmethod
    def dWdr_ref(r, h):
        q = np.asarray(r, dtype=float) / h
        d = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * np.clip(2 - q, 0, None) ** 2, 0.0))
        return _S2 / h**3 * d
