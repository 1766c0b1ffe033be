"""The paper's supersonic gas cylinder (examples/gas_cylinder) at a coarse 16 mm spacing."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import quanta
from conftest import load_example
from quanta.scene import load_scene
from quanta.simulation import Simulation

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "gas_cylinder"


@pytest.fixture(scope="module")
def coarse_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("gas") / "gas16.h5"
    sim = Simulation(load_scene(EXAMPLE / "scene.toml", overrides=["fluid.air.fill.spacing=0.016", "run.progress=false"]))
    sim.run(output=out)
    return sim, out


def test_drag_coefficient_and_bow_shock_at_16_mm(coarse_run, tmp_path):
    sim, out = coarse_run
    cmp = load_example("gas_cylinder")
    e = cmp.errors(out)
    assert abs(e["error"]) < 0.15, f"C_d {e['cd']:.3f} (16 mm; 1.37 at the default 4 mm)"
    run = quanta.load(out)
    fr = run.frame(-1)
    air, disc = fr["air"], fr["disc"]
    assert np.allclose(disc["v"], [[729.7, 0.0]])
    ahead = (air["x"][:, 0] > disc["x"][0, 0] + 0.1) & (abs(air["x"][:, 1] - 0.25) < 0.1)
    assert air["rho"][ahead].max() > 2.0 * 1.2, "no bow shock ahead of the disc"
    png = cmp.plot([out], tmp_path / "gas.png")
    assert Path(png).stat().st_size > 10000


def test_fluid_mass_is_kept_and_the_removal_is_reported(coarse_run):
    sim, out = coarse_run
    run = quanta.load(out)
    h = run.history
    assert np.ptp(h["air.mass"]) <= 1e-12 * h["air.mass"][0]
    assert any("removed" in e and "'air'" in e for e in run.events)
