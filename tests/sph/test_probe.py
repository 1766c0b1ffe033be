"""[[probe]]: a point where the history reads the fluid as a sensor would (the Shepard-normalised kernel average,
with the Adami wall particles' extrapolated pressure on a wall), and its refusals."""

import textwrap

import pytest
from conftest import load_example

import quanta
from quanta.errors import SceneError
from quanta.scene import load_scene_text
from quanta.simulation import Simulation

#: a 0.1 m column of water at rest in an Adami tank, its pressure hydrostatic from the start
COLUMN = """
[run]
end_time = 0.01
output_every = 0.01
progress = false

[domain]
box = [[-0.05, 0.15], [-0.05, 0.2]]

[body_force]
acceleration = [0.0, -9.81]

[sph]
kernel = { name = "wendland_c2" }
h_over_dx = 2.0
density = { name = "continuity" }
density_diffusion = { name = "delta_sph", delta = 0.1 }
eos = { name = "tait", c0 = 10.0 }
viscosity = { name = "laminar" }

[[fluid]]
name = "water"
rho0 = 1000.0
nu = 1.0e-3
fill = { rectangle = [[0.0, 0.1], [0.0, 0.1]], spacing = 0.005 }
pressure = "rho0 * 9.81 * (0.1 - y)"

[[wall]]
name = "tank"
model = { name = "adami" }
box = { inner = [[0.0, 0.1], [0.0, 0.15]], sides = ["left", "right", "bottom"] }
layers = 4

[[probe]]
name = "floor"
at = [0.05, 0.0]

[[probe]]
name = "side"
at = [0.1, 0.05]

[[probe]]
name = "inside"
at = [0.05, 0.05]
quantity = "vx"
"""


def column(extra: str = "") -> Simulation:
    return Simulation(load_scene_text(textwrap.dedent(COLUMN) + textwrap.dedent(extra), "column.toml"))


def test_a_wall_probe_reads_the_surface_pressure():
    sim = column()
    sim.run(max_steps=1)
    h = sim.phase("sph").history()
    rho_g = 1000.0 * 9.81
    assert h["floor.p"] == pytest.approx(rho_g * 0.1, rel=2e-3)  # the floor, under the whole column
    assert h["side.p"] == pytest.approx(rho_g * 0.05, rel=2e-3)  # the side wall at half depth
    assert abs(h["inside.vx"]) < 1e-3  # at rest


@pytest.mark.parametrize(
    "extra,key,says",
    [
        ('[[probe]]\nname = "p"\nat = [0.05, 0.05]\nfluid = "oil"\n', "probe[3].fluid", "the scene's fluids: water"),
        ('[[probe]]\nname = "p"\nat = [0.5, 0.05]\n', "probe[3].at", "outside [domain].box"),
        ('[[probe]]\nname = "floor"\nat = [0.05, 0.05]\n', "probe[3].name", "unique"),
        ('[[probe]]\nname = "p"\nat = [0.05, 0.05]\nquantity = "T"\n', "probe[3].quantity", "'p', 'rho', 'vx' or 'vy'"),
    ],
)
def test_a_bad_probe_is_refused_naming_the_key(extra, key, says):
    with pytest.raises(SceneError) as err:
        column(extra)
    assert key in str(err.value) and says in str(err.value), str(err.value)


def test_a_column_at_rest_holds_its_weight_on_the_floor(tmp_path):
    """Over 50 sound crossings (t = 0.5-1 s) the floor probe reads the column's weight per width, g M / W, within
    0.3 % (measured as examples/flow_classes/compare.py does): delta-SPH's hydrostatic correction takes the fluid's
    own compressibility rho_a / c_a^2 (with the reference rho0 / c0^2 the floor read +0.52 % in
    examples/flow_classes/hydrostatic.toml, its lowest row +30 Pa)."""
    text = textwrap.dedent(COLUMN).replace(
        "end_time = 0.01\noutput_every = 0.01", "end_time = 1.0\nhistory_every = 0.01"
    )
    Simulation(load_scene_text(text, "column.toml")).run(tmp_path / "column.h5", progress=False)
    row = load_example("flow_classes").hydrostatic(quanta.load(tmp_path / "column.h5"))
    assert abs(row["floor p / (g M / W) - 1 (second half)"]) < 3e-3, row
