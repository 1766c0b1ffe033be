import numpy as np

from quanta_sph.boundaries import Periodic
from quanta_sph.forces import UniformBodyForce


def test_periodic_wrap_keeps_positions_in_the_box():
    p = Periodic(Periodic.Params(axes=["x"]))
    x = np.array([[-0.1, 0.5], [1.05, -0.2], [0.3, 1.7], [2.9, 0.1]])
    p.apply(x, np.array([0.0, 0.0]), np.array([1.0, 1.0]))
    assert np.allclose(x[:, 0], [0.9, 0.05, 0.3, 0.9])
    assert np.allclose(x[:, 1], [0.5, -0.2, 1.7, 0.1])  # y is not periodic: untouched
    assert p.flags() == (True, False)


def test_uniform_body_force():
    f = UniformBodyForce.from_example(1)
    assert f.accel(0.3, 0.4, f.prm()) == (0.0, -9.81)
    assert not f.is_zero() and UniformBodyForce().is_zero()


def test_body_force_reaches_every_fluid_particle():
    from quanta.scene import Scene
    from quanta.simulation import Simulation
    from quanta_sph.bench import periodic_box_scene

    data = periodic_box_scene(100)
    data["body_force"] = {"acceleration": [0.5, -1.0]}
    sim = Simulation(Scene.from_dict(data))
    sim.phases[0].prime()
    assert np.allclose(sim.phases[0].store["a"], [0.5, -1.0])
    assert ("body_force", "uniform") in sim.phases[0].components_used()
