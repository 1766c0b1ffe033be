"""Particle shifting in the continuity equation (``[sph].shifting`` ``in_continuity``): the density follows the
particles' spacing as the shift changes it."""

import numpy as np
import pytest
from test_sph_rates import perturbed_box


def _summation(ph, x):
    """sum_b m_b W_ab over the periodic box, a's own term included (a NumPy oracle)."""
    st, L, h, k = ph.store, ph.length, ph.h, ph.kernel
    rho = np.empty(st.n)
    for a in range(st.n):
        d = x[a] - x
        d -= L * np.round(d / L)
        r = np.hypot(d[:, 0], d[:, 1])
        nb = r < k.support * h
        rho[a] = np.sum(st["m"][nb] * k.W_ref(r[nb], h))
    return rho


@pytest.mark.parametrize("in_continuity", [False, True])
def test_the_shift_changes_the_density_as_it_changes_the_spacing(in_continuity):
    """A shift dr just applied (as the drift applies it) changes the summed density sum_b m_b W_ab by
    sum_b m_b (dr_a - dr_b) . grad_a W_ab; with ``in_continuity`` the continuity rate over the step carries
    that change (to second order in dr), without it the rate does not see the shift at all."""
    _, ph, st = perturbed_box(seed=3, shifting={"name": "shifting", "in_continuity": in_continuity})
    dx = 1.0e-3  # periodic_box_scene's spacing
    rng = np.random.default_rng(7)
    dr = rng.normal(0.0, 1e-3 * dx, st["x"].shape)  # a shift of 0.1 % of a spacing, random in direction
    dt = 1e-5
    x0 = st["x"].copy()
    ph._density_rate(0.0)  # the rate of the unshifted particles (dt = 0: the shift is not read)
    plain = st["drho"].copy()
    st["x"][:] = x0 + dr
    st["dr_shift"][:] = dr
    before = _summation(ph, x0)
    after = _summation(ph, st["x"])
    st["x"][:] = x0  # the rate at the same positions as above: only the shift's term differs
    rho = st["rho"].copy()
    ph._density_rate(dt)
    st["rho"][:] = rho
    shifted = dt * (st["drho"] - plain)  # what the step's density change owes to the shift
    exact = after - before
    assert np.abs(exact).max() > 1e-3  # the shift changes the summed density measurably (rho ~ 1000)
    if in_continuity:
        assert np.abs(shifted - exact).max() < 0.02 * np.abs(exact).max()
    else:
        assert np.abs(shifted).max() == 0.0
