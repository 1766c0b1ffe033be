"""The body-frame supersonic cylinder's pieces: the free-slip velocity boundary particles show an inviscid gas,
and the measures of examples/gas_cylinder/compare.py (wall pressure, momentum balance, references) on fields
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
    fluid = body + 5.0 * t + 7.0 * n      # the gas around: sliding along the wall and moving away from it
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


def test_wall_pressure_fit_and_slab_flux_are_exact_on_linear_fields():
    cmp = load_example("gas_cylinder")
    dx = 0.01
    g = np.arange(-0.3, 0.3 + 1e-12, dx)
    x = np.array([(a, b) for a in g for b in g if a > 0.0])      # gas on one side of the line x = 0 only
    rho = 1.0 + x[:, 1] ** 2
    air = {"x": x, "h": np.full(len(x), 2 * dx), "p": 5.0 + 3.0 * x[:, 0] - 2.0 * x[:, 1], "rho": rho,
           "m": rho * dx * dx, "v": np.column_stack([2.0 + 0 * rho, 0 * rho])}
    nb = np.flatnonzero(np.hypot(x[:, 0], x[:, 1] - 0.05) < 4 * dx)
    assert cmp._mls_value(air, np.array([0.0, 0.05]), nb) == pytest.approx(5.0 - 0.1, abs=1e-12)
    # int (p + rho u^2) dy over y in [-0.3, 0.3] (61 lattice rows: the midpoint rule) on the line x = 0.105, from
    # the two columns a slab two spacings wide holds (x = 0.10 and 0.11; p is linear in x)
    exact = np.sum(5.0 + 3.0 * 0.105 - 2.0 * g + 4.0 * (1.0 + g**2)) * dx
    assert cmp._slab_flux(air, 0.105, 2.0 * dx) == pytest.approx(exact, rel=1e-12)


def test_references_and_the_mach_overrides():
    cmp = load_example("gas_cylinder")
    mean, lo, hi, n = cmp.measured(1.98)
    assert n == 4 and lo == 1.422 and hi == 1.482
    assert cmp.measured(2.90)[3] == 2 and cmp.measured(1.48)[3] == 4
    th, faired, symbols = cmp.measured_cp()
    assert th[0] == 0 and th[-1] == 180 and faired[0] == 1.670
    assert cmp.pitot_cp(1.98) == pytest.approx(1.654, abs=1e-3)   # the csv header's Rayleigh value
    scene = load_scene(EXAMPLE / "body_frame.toml", overrides=cmp.mach_overrides(2.90))
    assert scene.raw["fluid"][0]["velocity"][0] == scene.raw["open_boundary"][0]["model"]["velocity"][0] == 2.90 * cmp.C
    assert scene.raw["run"]["end_time"] == pytest.approx(24 * 0.2 / (2.90 * cmp.C))


def test_pressure_extrapolated_with_the_fluids_acceleration_or_the_bodys():
    """p_w = p_f + rho_f (g - a) . (x_w - x_f), a the body's acceleration (Adami) or the fluid's own: one fluid
    neighbour of weight W, its sums as the walls pass makes them."""
    from quanta_sph.walls import carried_state

    W, p, rho, r = 0.5, 1000.0, 2.0, np.array([-0.01, 0.02])      # x_w - x_f
    g, a_body, a_fluid = np.array([0.0, -9.81]), np.array([3.0, 1.0]), np.array([-400.0, 250.0])
    sums = dict(w=W, p=p * W, rx=rho * r[0] * W, ry=rho * r[1] * W, vx=0.0, vy=0.0, e=0.0,
                ra=rho * (a_fluid @ r) * W)
    for mode, a in ((0.0, a_body), (1.0, a_fluid)):
        prm = np.array([0.0, 2.0, mode])
        ok, pw, *_ = carried_state(*sums.values(), 0.0, 0.0, g[0], g[1], a_body[0], a_body[1], prm)
        assert ok and pw == pytest.approx(p + rho * (g - a) @ r, rel=1e-12)
    # the fluid's accelerations spike where a shock hits: its extrapolation stays within a factor 2 of the mean
    for a_spike, bound in ((np.array([1e7, 0.0]), 2.0), (np.array([-1e7, 0.0]), 0.5)):
        sums["ra"] = rho * (a_spike @ r) * W
        ok, pw, *_ = carried_state(*sums.values(), 0.0, 0.0, g[0], g[1], 0.0, 0.0, np.array([0.0, 2.0, 1.0]))
        assert pw == pytest.approx(bound * p)
