"""The deforming-solid FSI scenes (examples/elastic_flag fsi1-3, examples/elastic_gate) set up as their READMEs
say: two boundary-particle sets in one fluid, one boundary particle per flag disc with its cell's area, no fluid
left inside the flag or the gate, and the solid sub-cycled inside the fluid's step (their runs: the READMEs)."""

import re
from pathlib import Path

import pytest

from quanta.scene import load_scene
from quanta.simulation import Simulation
from quanta_coupling.measures import inside_solid, lattice_triangles

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize(
    "scene,solid",
    [
        ("elastic_flag/fsi1.toml", "flag"),
        ("elastic_flag/fsi2.toml", "flag"),
        ("elastic_flag/fsi3.toml", "flag"),
        ("elastic_gate/scene.toml", "gate"),
    ],
)
def test_the_fsi_scenes_set_up_with_no_fluid_in_the_solid(scene, solid):
    sim = Simulation(load_scene(EXAMPLES / scene, overrides=["run.progress=false"]))
    bodies = {b.name: b for c in sim.couplings for b in c.law.boundaries()}
    assert f"{solid}_boundary" in bodies
    d = sim.phase("bpm").views()[solid].data()
    assert bodies[f"{solid}_boundary"].n == d.n  # one boundary particle per disc
    water = sim.phase("sph").views()["water"].data()
    assert not inside_solid(d.x, d.radius, lattice_triangles(d.x, 2 * d.radius[0]), water.x).any()
    steps = " ".join(sim.describe_steps())  # what `quanta plan` states: the ratio chosen from the
    found = re.search(r"bpm sub-cycles (\d+) : 1", steps)  # two phases' stable steps
    assert found and int(found[1]) >= 2, steps


def test_cfd2_is_fsi2_with_every_disc_of_the_flag_held():
    """cfd2.toml, the benchmark's fluid test: FSI2's channel and flag, the flag held (its run: the README)."""
    cfd2 = load_scene(EXAMPLES / "elastic_flag/cfd2.toml", overrides=["run.progress=false"])
    fsi2 = load_scene(EXAMPLES / "elastic_flag/fsi2.toml", overrides=["run.progress=false"])
    for key in ("sph", "fluid", "wall", "open_boundary", "coupling"):
        assert cfd2.raw[key] == fsi2.raw[key], key
    sim = Simulation(cfd2)
    assert sim.phase("bpm").views()["flag"].data().n == 440
    motion = sim.phase("bpm").store["motion"]
    assert motion.shape[0] == 441 and (motion == 1).all()  # the cylinder's disc and every disc of the flag held
