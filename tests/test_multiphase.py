"""Several fluids: momentum and mass conservation, a stable two-layer rest state, a small lock exchange."""
import numpy as np
import pytest
from conftest import ROOT, load_example

from quanta.scene import load_scene
from quanta.simulation import Simulation
from quanta.testing import pressure, sph

LOCK = ROOT / "examples" / "lock_exchange" / "scene.toml"


@pytest.mark.parametrize("form", ["colagrossi_landrini", "hu_adams"])
def test_two_fluid_box_conserves_momentum_and_mass_over_a_run(form):
    """A stirred, doubly periodic box of two fluids (density ratio 2/3), no external force:
    after 200 steps the total momentum has not moved by more than round-off, and each fluid
    keeps its particles and its mass exactly."""
    sim, ph = sph.build(pressure.two_fluid_box({"name": form}))
    sph.stir(ph, seed=11, speed=0.05)
    st = ph.store
    scale = float(np.sum(st["m"][:, None] * np.abs(st["v"])))
    mass0 = {s.name: st["m"][st["set"] == s.index].sum() for s in st.sets}
    count0 = {s.name: int(np.sum(st["set"] == s.index)) for s in st.sets}
    p0 = (st["m"][:, None] * st["v"]).sum(axis=0)
    each0 = {n: (st["m"][st["set"] == i, None] * st["v"][st["set"] == i]).sum(axis=0) for i, n in enumerate(mass0)}
    for _ in range(200):
        ph.step(ph.stable_dt())
    p1 = (st["m"][:, None] * st["v"]).sum(axis=0)
    assert np.all(np.abs(p1 - p0) < 1e-12 * scale), (p1 - p0) / scale
    each1 = {n: (st["m"][st["set"] == i, None] * st["v"][st["set"] == i]).sum(axis=0) for i, n in enumerate(mass0)}
    assert any(np.abs(each1[n] - each0[n]).max() > 1e-6 * scale for n in each0), "the fluids exchanged no momentum"
    for s in st.sets:
        sel = st["set"] == s.index
        assert int(sel.sum()) == count0[s.name]
        assert st["m"][sel].sum() == mass0[s.name]


def two_layer(dx=5e-3, rho_heavy=1466.0):
    """Heavy (1466) under light (1000) fluid between Adami walls, periodic along x, hydrostatic start,
    with the lock-exchange example's [sph] components."""
    import tomllib

    example_sph = tomllib.loads(LOCK.read_text())["sph"]
    L, H = 0.2, 0.16
    p = f"1000.0 + 1000.0 * 9.81 * 0.08 + {rho_heavy} * 9.81 * (0.08 - y)"
    return {
        "run": {"end_time": 0.2, "progress": False},
        "domain": {"box": [[0.0, L], [-0.02, H + 0.02]], "periodic": ["x"]},
        "body_force": {"acceleration": [0.0, -9.81]},
        "time_step": {"cfl": 0.25},
        "sph": example_sph,
        "fluid": [
            {"name": "light", "rho0": 1000.0, "nu": 1e-6, "fill": {"rectangle": [[0.0, L], [0.08, H]], "spacing": dx},
             "pressure": "1000.0 + 1000.0 * 9.81 * (0.16 - y)"},
            {"name": "heavy", "rho0": rho_heavy, "nu": 1e-6, "fill": {"rectangle": [[0.0, L], [0.0, 0.08]], "spacing": dx},
             "pressure": p},
        ],
        "wall": [{"name": "tank", "model": {"name": "adami", "clamp_negative": False},
                  "box": {"inner": [[0.0, L], [0.0, H]], "sides": ["bottom", "top"]}, "layers": 3}],
    }


@pytest.mark.parametrize("rho_heavy", [1466.0, 2000.0])
def test_stable_two_layers_stay_at_rest(rho_heavy):
    """The hydrostatic start of two layers (density ratios 0.68 and 0.5) is in equilibrium: after
    0.2 s (about 1300 steps) no particle moves faster than 1 % of the lock-exchange front speed
    sqrt(g' H) / 2 = 0.35 m/s (at 0.68), and the interface stays where it was."""
    from quanta.scene import Scene

    sim = Simulation(Scene.from_dict(two_layer(rho_heavy=rho_heavy)))
    sim.run(progress=False)
    st = sim.phases[0].store
    fl = st["kind"] == 0
    assert np.hypot(*st["v"][fl].T).max() < 3.5e-3
    heavy = st["set"] == 1
    assert st["x"][heavy, 1].max() < 0.08 + 0.5 * 5e-3


def test_small_lock_exchange_runs_the_heavy_fluid_under_the_light(tmp_path):
    """dx = 10 mm (1216 particles) to t* = 3.1: the heavy fluid runs left along the bottom, the
    light one right along the lid, at speeds of the order of the theory's; mass exact."""
    cmp = load_example("lock_exchange")
    out = tmp_path / "lock.h5"
    ov = ["fluid.light.fill.spacing=0.01", "fluid.heavy.fill.spacing=0.01", "run.end_time=0.4",
          "run.output_times=[]", "run.output_every=0.05", "run.progress=false"]
    Simulation(load_scene(LOCK, overrides=ov)).run(output=out, progress=False)
    fr = cmp.fronts(out)
    assert fr["heavy"][-1] > 0.5 * fr["problem"]["H"] and fr["light"][-1] > 0.5 * fr["problem"]["H"]
    f = cmp.froude(fr)
    for which in ("heavy", "light"):  # coarse: within a factor of two of the theory, not the 15 % of the example
        assert 0.5 < f[which]["Fr"] / f[which]["theory"] < 1.5, (which, f[which])
    c = cmp.conservation(out)
    assert c["light"]["mass"] == 0.0 and c["heavy"]["mass"] == 0.0
    assert c["light"]["particles"][0] == c["light"]["particles"][1]
    assert c["momentum"]["mass_history"] < 1e-14
