"""The body-frame supersonic cylinder's pieces: the free-slip velocity boundary particles show an inviscid gas,
and the measures of examples/gas_cylinder/compare.py (wall pressure, momentum fluxes, references) on fields
whose answers are known."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import load_example
from quanta.errors import SceneError
from quanta.scene import load_scene
from quanta_sph.walls import free_slip_state_velocity

from test_gas_cylinder import EXAMPLE


@pytest.mark.parametrize("normal", [(1.0, 0.0), (0.6, -0.8)])
def test_free_slip_keeps_the_fluids_tangential_velocity_and_the_bodys_normal_one(normal):
    n = np.array(normal)
    t = np.array([-n[1], n[0]])
    body = np.array([3.0, -2.0])
    fluid = body + 5.0 * t + 7.0 * n  # the gas around: sliding along the wall and moving away from it
    # sum rho_f (x_w - x_f) W points into the body: its fluid neighbours lie along +n
    rx, ry = -2.5 * n
    vx, vy = free_slip_state_velocity(fluid[0], fluid[1], rx, ry, body[0], body[1])
    v = np.array([vx, vy])
    assert np.isclose(v @ t, fluid @ t) and np.isclose(v @ n, body @ n)
    # no direction (fluid all round): the particle's own velocity
    assert free_slip_state_velocity(fluid[0], fluid[1], 0.0, 0.0, body[0], body[1]) == (body[0], body[1])


def test_the_old_no_slip_key_says_what_replaced_it():
    with pytest.raises(SceneError) as e:
        load_scene(EXAMPLE / "body_frame.toml", overrides=["coupling.0.no_slip=false"])
    msg = str(e.value)
    assert "coupling[0].no_slip" in msg and "wall_velocity" in msg and '"body"' in msg and '"free_slip"' in msg


def test_wall_pressure_fit_is_exact_on_linear_fields():
    cmp = load_example("gas_cylinder")
    dx = 0.01
    g = np.arange(-0.3, 0.3 + 1e-12, dx)
    x = np.array([(a, b) for a in g for b in g if a > 0.0])  # gas on one side of the line x = 0 only
    rho = 1.0 + x[:, 1] ** 2
    air = {
        "x": x,
        "h": np.full(len(x), 2 * dx),
        "p": 5.0 + 3.0 * x[:, 0] - 2.0 * x[:, 1],
        "rho": rho,
        "m": rho * dx * dx,
        "v": np.column_stack([2.0 + 0 * rho, 0 * rho]),
    }
    nb = np.flatnonzero(np.hypot(x[:, 0], x[:, 1] - 0.05) < 4 * dx)
    assert cmp._mls_value(air, np.array([0.0, 0.05]), nb) == pytest.approx(5.0 - 0.1, abs=1e-12)


def test_momentum_flux_of_the_pair_forces_in_a_uniform_stream():
    """A uniform stream on a lattice, periodic across (p 5, rho 1.2, u 2): the flux through a line is (p + rho u^2)
    times the strip's height (the pair forces give p to the lattice's own sum of the kernel, 0.2 %; the slab
    the advection exactly); through a circle the pair forces cancel; the viscosity adds nothing (no approach)."""
    from quanta_sph.kernels import WendlandC2

    cmp = load_example("gas_cylinder")
    dx, ly = 0.01, 0.2
    gx, gy = (np.arange(60) + 0.5) * dx, (np.arange(20) + 0.5) * dx
    x = np.array([(a, b) for a in gx for b in gy])
    n = len(x)
    air = {
        "x": x,
        "h": np.full(n, 2 * dx),
        "p": np.full(n, 5.0),
        "rho": np.full(n, 1.2),
        "m": np.full(n, 1.2 * dx * dx),
        "v": np.column_stack([np.full(n, 2.0), np.zeros(n)]),
    }
    forces = cmp.PairForces(WendlandC2, (1.0, 2.0, 0.01), 0.0, ly)
    flux = forces.line_flux(air, 0.3, 2 * dx)
    assert flux == pytest.approx((5.0 + 1.2 * 4.0) * ly, rel=3e-3)
    assert flux - 1.2 * 4.0 * ly == pytest.approx(5.0 * ly, rel=3e-3)
    r = np.hypot(x[:, 0] - 0.3, x[:, 1] - 0.1)
    f = forces.across(air, r < 0.06, r < 0.2)
    assert np.hypot(*f) < 1e-9 * 5.0 * ly


def test_references_and_the_mach_overrides():
    cmp = load_example("gas_cylinder")
    mean, lo, hi, n = cmp.measured(1.98)
    assert n == 4 and lo == 1.422 and hi == 1.482
    assert cmp.measured(2.90)[3] == 2 and cmp.measured(1.48)[3] == 4
    th, faired, symbols = cmp.measured_cp()
    assert th[0] == 0 and th[-1] == 180 and faired[0] == 1.670
    assert cmp.pitot_cp(1.98) == pytest.approx(1.654, abs=1e-3)  # the csv header's Rayleigh value
    scene = load_scene(EXAMPLE / "body_frame.toml", overrides=cmp.mach_overrides(2.90))
    assert scene.raw["fluid"][0]["velocity"][0] == scene.raw["open_boundary"][0]["model"]["velocity"][0] == 2.90 * cmp.C
    assert scene.raw["run"]["end_time"] == pytest.approx(24 * 0.2 / (2.90 * cmp.C))


def test_pressure_extrapolated_with_the_fluids_acceleration_or_the_bodys():
    """p_w = p_f + rho_f (g - a) . (x_w - x_f), a the body's acceleration (Adami) or the fluid's own: one fluid
    neighbour of weight W, its sums as the walls pass makes them."""
    from quanta_sph.walls import carried_state

    W, p, rho, r = 0.5, 1000.0, 2.0, np.array([-0.01, 0.02])  # x_w - x_f
    g, a_body, a_fluid = np.array([0.0, -9.81]), np.array([3.0, 1.0]), np.array([-400.0, 250.0])
    sums = dict(w=W, p=p * W, rx=rho * r[0] * W, ry=rho * r[1] * W, vx=0.0, vy=0.0, e=0.0, ra=rho * (a_fluid @ r) * W)
    for mode, a in ((0.0, a_body), (1.0, a_fluid)):
        prm = np.array([0.0, 2.0, mode])
        ok, pw, *_ = carried_state(*sums.values(), 0.0, 0.0, g[0], g[1], a_body[0], a_body[1], 0.0, prm)
        assert ok and pw == pytest.approx(p + rho * (g - a) @ r, rel=1e-12)
    # the fluid's accelerations spike where a shock hits: its extrapolation stays within a factor 2 of the mean
    for a_spike, bound in ((np.array([1e7, 0.0]), 2.0), (np.array([-1e7, 0.0]), 0.5)):
        sums["ra"] = rho * (a_spike @ r) * W
        ok, pw, *_ = carried_state(*sums.values(), 0.0, 0.0, g[0], g[1], 0.0, 0.0, 0.0, np.array([0.0, 2.0, 1.0]))
        assert pw == pytest.approx(bound * p)


def test_fluid_extrapolation_keeps_a_liquids_suction():
    """A liquid's pressure is relative: with "fluid" extrapolation a boundary particle in a wake's suction gets
    p_f + rho_f (g - a_f) . r, not a bound of it. The bounds are measured from the EOS's pressure at zero density
    (Tait: p_b - B), and bounding p itself had set every negative mean to twice itself (FSI2's flag)."""
    from quanta_sph.eos import tait_pressure
    from quanta_sph.walls import carried_state

    rho0, c0, gamma = 1000.0, 15.0, 7.0
    prm_eos = np.array([rho0, c0, gamma, rho0 * c0**2 / gamma, 0.0])
    pvac = tait_pressure(0.0, 0.0, prm_eos)
    assert pvac == pytest.approx(-rho0 * c0**2 / gamma)
    W, rho, r = 0.5, 1000.0, np.array([0.0, 0.004])
    for p, a in ((-300.0, np.array([0.0, 20.0])), (-300.0, np.array([0.0, -20.0])), (5.0, np.array([0.0, 50.0]))):
        sums = dict(w=W, p=p * W, rx=rho * r[0] * W, ry=rho * r[1] * W, vx=0.0, vy=0.0, e=0.0, ra=rho * (a @ r) * W)
        ok, pw, *_ = carried_state(*sums.values(), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, pvac, np.array([0.0, 2.0, 1.0]))
        assert ok and pw == pytest.approx(p - rho * a @ r, rel=1e-12)
    # and a spike is still bounded, now by a factor 2 of the pressure above pvac
    sums["ra"] = rho * 1e9 * r[1] * W
    ok, pw, *_ = carried_state(*sums.values(), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, pvac, np.array([0.0, 2.0, 1.0]))
    assert pw == pytest.approx(pvac + 0.5 * (5.0 - pvac))
