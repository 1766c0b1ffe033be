"""The conformance suite of the ``coupling`` role (any law, ours or a third party's).

``check_all(law)`` runs

* the core's generic checks on sample sets (:mod:`quanta.testing.coupling`): forces and
  moments cancel (torque = sum of r x f about the disc centre), nothing beyond the law's
  cutoff, the same forces after translating and rotating both sets, and the law's energy
  promise (:attr:`~quanta.coupling.CouplingLaw.energy`);
* for a law between a fluid and a solid, :func:`check_closed_box`: water in a doubly periodic
  box with one moving, spinning BPM disc, coupled by the law, 1000 steps: the total linear
  momentum of fluid and disc stays constant to round-off.
"""
from __future__ import annotations

import numpy as np

from quanta.testing import coupling as generic

L = 0.02


def closed_box_scene(law) -> dict:
    """A doubly periodic 20 mm water box (1 mm spacing, no gravity) with one steel disc of radius
    2.5 mm at its centre moving at (0.1, 0.05) m/s, coupled to the water by ``law``."""
    R = 2.5e-3
    c = 0.5 * L
    return {
        "run": {"end_time": 1.0, "progress": False},
        "domain": {"box": [[0.0, L], [0.0, L]], "periodic": ["x", "y"]},
        "sph": {"kernel": {"name": "cubic_spline"}, "density": {"name": "continuity"},
                "eos": {"name": "tait", "c0": 10.0}, "viscosity": {"name": "laminar"}},
        "fluid": [{"name": "water", "rho0": 1000.0, "nu": 1.0e-6,
                   "fill": {"rectangle": [[0.0, L], [0.0, L]], "spacing": 1.0e-3}}],
        "bpm": {"thickness": 1.0, "contact": {"name": "linear", "kn": 1e6, "ks": 1e6, "friction": 0.0}},
        "solid": [{"name": "disc", "density": 7800.0, "velocity": ["0.1", "0.05"],
                   "genesis": {"name": "lattice", "radius": R, "box": [[c - R, c + R], [c - R, c + R]]}}],
        "coupling": [{"name": law.name, "between": ["water", "disc"], **law.params.model_dump()}],
    }


def _momentum(sim):
    w = sim.phase("sph").views()["water"].data()
    bpm = sim.phase("bpm")
    d = bpm.views()["disc"].data()
    v = bpm.asm.v  # on-time velocity (the view shows the displacement-averaged one after sub-cycling)
    p = (w.m[:, None] * w.v).sum(axis=0) + (d.m[:, None] * v).sum(axis=0)
    return p, np.abs(w.m[:, None] * w.v).sum() + np.abs(d.m[:, None] * v).sum()


def check_closed_box(law, registry=None, steps: int = 1000, spin: float = 40.0) -> None:
    """Total linear momentum of water + a moving, spinning disc conserved to round-off over ``steps``."""
    from quanta.registry import Registry
    from quanta.scene import Scene
    from quanta.simulation import Simulation
    from quanta.triggers import EverySteps

    if tuple(law.kinds) != ("fluid", "solid"):
        return
    registry = registry if registry is not None else Registry()
    sim = Simulation(Scene.from_dict(closed_box_scene(law), registry=registry, source=f"<{law.name} closed box>"))
    sim.phase("bpm").asm.om[:] = spin  # rad/s
    rows = []
    sim.run(max_steps=steps, observers=[(EverySteps(10), lambda s: rows.append(_momentum(s)))])
    assert sim.step == steps, f"{law.name}: the closed box stopped at step {sim.step}"
    p0 = rows[0][0]
    drift = max(np.abs(p - p0).max() / scale for p, scale in rows)
    assert drift < 1e-12, f"{law.name}: total momentum of fluid + disc drifted by {drift:.3g} of sum |m v| over {steps} steps"
    ids, f, _ = sim.phase("bpm").views()["disc"].force()
    assert np.abs(f).max() > 0, f"{law.name}: no force on the disc in the closed box (the check cannot judge it)"


def check_all(law, registry=None) -> None:
    generic.check_all(law, registry)
    check_closed_box(law, registry)
