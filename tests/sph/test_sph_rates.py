"""The SPH pair loop: momentum conservation, rest states, wall terms, against a NumPy oracle."""

import numpy as np
import pytest

from quanta.scene import Scene
from quanta.simulation import Simulation
from quanta_sph.bench import periodic_box_scene


def perturbed_box(n=400, seed=0, tait=True, shifting=None):
    data = periodic_box_scene(n)
    if not tait:
        data["sph"]["eos"] = {"name": "linear", "c0": 10.0, "background_pressure": 1e4}
    if shifting is not None:
        data["sph"]["shifting"] = shifting
    sim = Simulation(Scene.from_dict(data))
    ph = sim.phases[0]
    st = ph.store
    rng = np.random.default_rng(seed)
    dx = data["fluid"][0]["fill"]["spacing"]
    st["x"][:] += rng.uniform(-0.2, 0.2, st["x"].shape) * dx
    st["v"][:] = rng.normal(0, 0.1, st["v"].shape)
    st["rho"][:] = 1000.0 * (1 + rng.uniform(-0.01, 0.01, st.n))
    ph._wrap(0.0)
    ph.prime()
    return sim, ph, st


@pytest.mark.parametrize("tait", [True, False])
def test_pair_forces_conserve_momentum_in_a_periodic_box(tait):
    sim, ph, st = perturbed_box(tait=tait)
    ma = st["m"][:, None] * st["a"]
    total = ma.sum(axis=0)
    scale = np.abs(ma).sum()
    assert scale > 0
    assert np.all(np.abs(total) < 1e-12 * scale), (total, scale)


def reference_rates(ph):
    """A slow, readable NumPy oracle of the fluid-fluid rates (continuity, pressure, laminar)."""
    st = ph.store
    x, v, rho, p, m = st["x"], st["v"], st["rho"], st["p"], st["m"]
    L = ph.length
    h = ph.h
    kern = ph.kernel
    mu = ph.mu_mat[st["mat"]]
    eta2 = ph.visc_prm[0] * h * h
    acc = np.zeros_like(v)
    drho = np.zeros_like(rho)
    for a in range(st.n):
        d = x[a] - x
        d -= L * np.round(d / L)
        r = np.hypot(d[:, 0], d[:, 1])
        nb = (r < kern.support * h) & (np.arange(st.n) != a)
        dd, rr = d[nb], r[nb]
        F = kern.dWdr_ref(rr, h) / rr
        vab = v[a] - v[nb]
        drho[a] = np.sum(m[nb] * np.sum(vab * dd, axis=1) * F)
        fp = -m[nb] * (p[a] / rho[a] ** 2 + p[nb] / rho[nb] ** 2) * F
        visc = m[nb] * (mu[a] + mu[nb]) * rr**2 * F / (rho[a] * rho[nb] * (rr**2 + eta2))
        acc[a] = np.sum(fp[:, None] * dd + visc[:, None] * vab, axis=0)
    return acc, drho


def test_rates_match_numpy_oracle():
    sim, ph, st = perturbed_box(n=196, seed=3)
    acc, drho = reference_rates(ph)
    assert np.allclose(st["a"], acc, rtol=1e-9, atol=1e-9 * np.abs(acc).max())
    assert np.allclose(st["drho"], drho, rtol=1e-9, atol=1e-9 * np.abs(drho).max())


def reference_density(ph, shepard):
    """NumPy oracle of summation density, sum_b m_b W_ab (self included), and of the Shepard filter."""
    st = ph.store
    x, rho, m, L, h = st["x"], st["rho"], st["m"], ph.length, ph.h
    out = np.empty(st.n)
    for a in range(st.n):
        d = x[a] - x
        d -= L * np.round(d / L)
        w = ph.kernel.W_ref(np.hypot(d[:, 0], d[:, 1]), h)
        out[a] = np.sum(m * w) / (np.sum(m / rho * w) if shepard else 1.0)
    return out


@pytest.mark.parametrize("shepard", [False, True])
def test_density_sum_and_shepard_filter_match_numpy_oracle(shepard):
    """The summation pass and the Shepard filter (generated apart since 0.2) against the oracle."""
    data = periodic_box_scene(196)
    data["sph"]["density"] = {"name": "continuity", "shepard_every": 1} if shepard else {"name": "summation"}
    sim = Simulation(Scene.from_dict(data))
    ph = sim.phases[0]
    st = ph.store
    rng = np.random.default_rng(7)
    st["x"][:] += rng.uniform(-0.2, 0.2, st["x"].shape) * data["fluid"][0]["fill"]["spacing"]
    st["rho"][:] = 1000.0 * (1 + rng.uniform(-0.02, 0.02, st.n))
    ph._wrap(0.0)
    ph._neighbours()
    want = reference_density(ph, shepard)
    ph._density_sum(shepard=shepard)
    assert np.allclose(st["rho"], want, rtol=1e-12)
    assert shepard or not np.allclose(want, 1000.0, rtol=1e-3)  # the positions did change the sums


def test_rates_are_deterministic():
    a1 = perturbed_box(seed=5)[2]["a"].copy()
    a2 = perturbed_box(seed=5)[2]["a"].copy()
    assert np.array_equal(a1, a2)


def test_fluid_at_rest_on_a_lattice_feels_no_force():
    sim = Simulation(Scene.from_dict(periodic_box_scene(400)))
    ph = sim.phases[0]
    ph.prime()
    st = ph.store
    assert np.abs(st["a"]).max() < 1e-12 and np.abs(st["drho"]).max() < 1e-12


@pytest.mark.parametrize("model", ["morris", "repulsive"])
def test_fluid_at_rest_between_walls_stays_at_rest(model, channel_toml, write_scene):
    """No body force, fluid at rest: wall terms add no force along the wall, none on the bulk."""
    from quanta.scene import load_scene

    text = channel_toml.replace('"morris"', f'"{model}"').replace(
        "acceleration = [2.0e-4, 0.0]", "acceleration = [0.0, 0.0]"
    )
    sim = Simulation(load_scene(write_scene(text)))
    ph = sim.phases[0]
    ph.prime()
    st = ph.store
    fl = st["kind"] == 0
    assert np.abs(st["a"][fl, 0]).max() < 1e-15
    if model == "morris":  # walls complete the kernel support: no force at all
        assert np.abs(st["a"][fl]).max() < 1e-12


def test_morris_fictitious_velocity():
    from quanta_sph.walls import morris_velocity

    prm = np.array([10.0])
    # wall along y = 0 (normal +y); wall particle 1 spacing deep (d_b = 1); fluid particle at y = 0.5 (d_a = 0.5)
    vx, vy = morris_velocity(2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.3, 1.5, prm)
    assert np.isclose(vx, -(1.0 / 0.5) * 2.0) and vy == 0.0
    # moving wall: v_b = v_w - (d_b/d_a)(v_a - v_w)
    vx, _ = morris_velocity(2.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.3, 1.5, prm)
    assert np.isclose(vx, 1.0 - 2.0 * (2.0 - 1.0))
    # capped by beta_max when the fluid particle nearly touches the wall
    vx, _ = morris_velocity(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.001, np.array([1.5]))
    assert np.isclose(1.0 - vx, 1.5)


def test_repulsive_force_only_inside_cutoff_and_repulsive():
    from quanta_sph.walls import repulsive_force

    prm = np.array([1.0, 1.0, 12.0, 4.0, 1.0])
    assert repulsive_force(1.2, 0.0, 1.2, 1.0, prm) == (0.0, 0.0)
    fx, fy = repulsive_force(0.5, 0.0, 0.5, 1.0, prm)
    assert fx > 0 and fy == 0.0  # pushes fluid particle a away from wall particle b


def test_free_slip_channel_is_a_plug_flow(channel_toml, write_scene):
    """With free-slip plates the body force accelerates the whole channel uniformly: u = F t."""
    from quanta.scene import load_scene

    text = channel_toml.replace('"morris"', '"free_slip"')
    sim = Simulation(load_scene(write_scene(text), overrides=["run.end_time=0.02"]))
    sim.run(progress=False)
    st = sim.phases[0].store
    u = st["v"][st["kind"] == 0]
    assert np.allclose(u[:, 0], 2.0e-4 * 0.02, rtol=1e-6) and np.abs(u[:, 1]).max() < 1e-12


def test_adami_walls_hold_a_hydrostatic_column(write_scene):
    """A water column at rest under gravity starts in equilibrium with extrapolated wall pressure."""
    from quanta.scene import load_scene

    text = """
    [run]
    end_time = 0.05
    progress = false
    [domain]
    box = [[-0.2, 1.2], [-0.2, 0.7]]
    [body_force]
    acceleration = [0.0, -9.81]
    [sph]
    kernel = { name = "wendland_c2" }
    h_over_dx = 2.0
    time_step = { cfl = 0.1 }
    eos = { name = "tait", c0 = 20.0 }
    viscosity = { name = "artificial", alpha = 0.05, beta = 0.0 }
    [[fluid]]
    name = "water"
    rho0 = 1000.0
    fill = { rectangle = [[0.0, 1.0], [0.0, 0.5]], spacing = 0.05 }
    pressure = "1000*9.81*(0.5 - y)"
    [[wall]]
    name = "tank"
    model = { name = "adami" }
    box = { inner = [[0.0, 1.0], [0.0, 0.5]], sides = ["left", "right", "bottom"] }
    layers = 4
    """
    sim = Simulation(load_scene(write_scene(text)))
    ph = sim.phases[0]
    ph.prime()
    st = ph.store
    fl = st["kind"] == 0
    interior = fl & (st["x"][:, 1] > 0.1) & (st["x"][:, 1] < 0.35) & (np.abs(st["x"][:, 0] - 0.5) < 0.3)
    assert np.abs(st["a"][interior, 1]).max() < 0.05 * 9.81
    walls = st["kind"] != 0
    assert st["p"][walls].max() > 0.9 * 1000 * 9.81 * 0.5  # the bottom wall carries the column's weight
    sim.run(progress=False)
    assert np.abs(st["v"][st["kind"] == 0]).max() < 0.05


def test_an_undamped_sound_wave_keeps_its_amplitude():
    """A standing sound wave in a periodic box with no viscosity: the leapfrog (rho advanced like a
    position) keeps its amplitude over 10 periods. The scheme before issue 5 (rho kicked by half steps)
    grew it by 1 + (omega dt)^2 / 8 per step, about x 2.2 over these 10 periods."""
    data = periodic_box_scene(400)
    L = data["domain"]["box"][0][1]
    data["sph"].pop("viscosity")
    data["fluid"][0]["nu"] = 0.0
    data["sph"]["eos"] = {"name": "linear", "c0": 10.0}
    data["fluid"][0]["density"] = f"1000.0 * (1.0 + 1.0e-3 * cos(2.0 * pi * x / {L}))"
    sim = Simulation(Scene.from_dict(data))
    ph = sim.phases[0]
    ph.prime()
    st = ph.store
    dt = ph.stable_dt()
    period = L / 10.0  # wavelength / c0
    steps = int(round(period / dt))
    peaks = []
    for _ in range(10):
        peak = 0.0
        for _ in range(steps):
            ph.step(dt)
            peak = max(peak, float(np.abs(st["v"][:, 0]).max()))
        peaks.append(peak)
    assert 0.9 < peaks[-1] / peaks[0] < 1.03, peaks


def test_lattice_stability_bench_tells_stable_from_unstable():
    """`quanta bench sph-lattice-stability`: under 4000 Pa a square lattice with Wendland C2 grows
    from a 1e-9 dx seed at h = 1.3 dx and stays at rest at h = 2 dx (docs/stability.md)."""
    from quanta_sph.bench import lattice_stability

    lines = list(lattice_stability(kernels="wendland_c2", h_over_dx="1.3,2.0", time_s=0.3))
    rows = {float(line.split()[1]): line.split()[-1] for line in lines[2:]}
    assert rows == {1.3: "unstable", 2.0: "stable"}, lines
