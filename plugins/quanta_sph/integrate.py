"""Time integration and checks for the SPH phase (component-independent loops).

Leapfrog in kick-drift-kick form with the density treated like a position (its rate depends
on the velocities, the acceleration on the density):
``v += dt/2 a; x += dt v`` | ``rho += dt drho(x, v)`` | rates at the new positions and densities |
``v += dt/2 a``.  Kicking rho by half steps like v instead (rates of the old velocities) makes
every acoustic mode grow by 1 + (omega dt)^2 / 8 per step: with no viscosity a fluid at rest
blows up within a few hundred steps (docs/design.md).
Only fluid particles move; wall particles whose density evolves integrate rho.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True)
def kick(v, a, kind, dt):
    """Half a step of velocity (fluid particles)."""
    h = 0.5 * dt
    for i in prange(v.shape[0]):
        if kind[i] == 0:
            v[i, 0] += h * a[i, 0]
            v[i, 1] += h * a[i, 1]


@njit(parallel=True, cache=True)
def kick_force(v, f, m, kind, dt):
    """Half a step of velocity from a force per particle (N/m; the held coupling force), fluid particles."""
    h = 0.5 * dt
    for i in prange(v.shape[0]):
        if kind[i] == 0:
            v[i, 0] += h * f[i, 0] / m[i]
            v[i, 1] += h * f[i, 1] / m[i]


@njit(cache=True)
def outside(x, kind, lo, hi, per_x, per_y):
    """Mask of the fluid particles past a non-periodic side of the box [lo, hi]."""
    out = np.zeros(x.shape[0], np.bool_)
    for i in range(x.shape[0]):
        if kind[i] == 0 and (
            (not per_x and (x[i, 0] < lo[0] or x[i, 0] > hi[0])) or (not per_y and (x[i, 1] < lo[1] or x[i, 1] > hi[1]))
        ):
            out[i] = True
    return out


@njit(parallel=True, cache=True)
def drift_density(rho, drho, kind, evolves, dt):
    """A whole step of density (fluid and evolving wall particles)."""
    for i in prange(rho.shape[0]):
        if evolves[kind[i]]:
            rho[i] += dt * drho[i]


@njit(parallel=True, cache=True)
def kick_energy(e, de, kind, dt):
    """Half a step of specific internal energy (fluid particles)."""
    h = 0.5 * dt
    for i in prange(e.shape[0]):
        if kind[i] == 0:
            e[i] += h * de[i]


@njit(parallel=True, cache=True)
def drift(x, v, kind, dt):
    """A whole step of position (fluid particles only)."""
    for i in prange(x.shape[0]):
        if kind[i] == 0:
            x[i, 0] += dt * v[i, 0]
            x[i, 1] += dt * v[i, 1]


@njit(parallel=True, cache=True)
def shift(x, dr, kind):
    """Apply a particle shift (fluid particles only)."""
    for i in prange(x.shape[0]):
        if kind[i] == 0:
            x[i, 0] += dr[i, 0]
            x[i, 1] += dr[i, 1]


@njit(parallel=True, cache=True)
def transport_velocity(v, dr, kind, dt, out):
    """out = v + dr / dt for fluid particles (the velocity they moved with over a step whose drift was followed by
    the shift dr), v for the others: the velocity the continuity equation reads when the shift is in it."""
    inv = 1.0 / dt
    for i in prange(v.shape[0]):
        if kind[i] == 0:
            out[i, 0] = v[i, 0] + dr[i, 0] * inv
            out[i, 1] = v[i, 1] + dr[i, 1] * inv
        else:
            out[i, 0] = v[i, 0]
            out[i, 1] = v[i, 1]


@njit(parallel=True, cache=True)
def drift_corrected(x, v, dv, kind, dt):
    """A whole step of position with a velocity correction (XSPH): x += dt (v + dv)."""
    for i in prange(x.shape[0]):
        if kind[i] == 0:
            x[i, 0] += dt * (v[i, 0] + dv[i, 0])
            x[i, 1] += dt * (v[i, 1] + dv[i, 1])


# codes returned by health(); the phase turns them into messages
OK, NONFINITE_X, NONFINITE_V, NONFINITE_RHO, RHO_LOW, RHO_HIGH, TOO_FAST, LEFT_DOMAIN = range(8)


@njit(cache=True)
def health(x, v, rho, kind, evolves, mat, rho0, c0, lo, hi, per_x, per_y, rmin, rmax, mach):
    """First particle that is not healthy, as ``(code, index)``; ``(0, -1)`` if all are."""
    for i in range(x.shape[0]):
        k = kind[i]
        if k != 0 and evolves[k] == 0:
            continue
        if not (math.isfinite(rho[i])):
            return NONFINITE_RHO, i
        ratio = rho[i] / rho0[mat[i]]
        if ratio < rmin:
            return RHO_LOW, i
        if ratio > rmax:
            return RHO_HIGH, i
        if k != 0:
            continue
        if not (math.isfinite(x[i, 0]) and math.isfinite(x[i, 1])):
            return NONFINITE_X, i
        if not (math.isfinite(v[i, 0]) and math.isfinite(v[i, 1])):
            return NONFINITE_V, i
        if v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] > (mach * c0[mat[i]]) ** 2:
            return TOO_FAST, i
        if (not per_x and (x[i, 0] < lo[0] or x[i, 0] > hi[0])) or (not per_y and (x[i, 1] < lo[1] or x[i, 1] > hi[1])):
            return LEFT_DOMAIN, i
    return OK, -1


__all__ = ["kick", "kick_force", "outside", "drift_density", "kick_energy", "drift", "drift_corrected", "health", "np"]
