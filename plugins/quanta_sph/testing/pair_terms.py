"""Conformance of a pair-term component of a slot of its own (:class:`quanta_sph.terms.TermComponent`).

A plugin that defines such a role returns this module as its suite (``quanta_conformance``:
``{"surface_tension": quanta_sph.testing.pair_terms}``). The checks run the component's terms in a doubly
periodic box of two fluids of equal density (a square region of the second inside the first, the positions
jittered by a quarter spacing), and take its share of the accelerations as the difference from the same scene
without it:

- momentum: the term's forces sum to zero (its pair forces are equal and opposite);
- no force on a uniform field: one fluid on its lattice at rest, the term adds nothing;
- translation: the same particles moved across the periodic box feel the same accelerations;
- rotation: turned by a quarter turn about the box's centre, they feel the accelerations turned with them.
"""
from __future__ import annotations

import numpy as np

L = 0.4
DX = 0.02
SCENE = """
[run]
end_time = 1.0
progress = false
threads = 1

[domain]
box = [[0.0, {L}], [0.0, {L}]]
periodic = ["x", "y"]

[sph]
kernel = {{ name = "wendland_c2" }}
h_over_dx = 2.0
density = {{ name = "multiphase_continuity" }}
pressure_gradient = {{ name = "colagrossi_landrini" }}
eos = {{ name = "tait", c0 = 10.0 }}
{SLOT}
[[fluid]]
name = "outer"
rho0 = 1.0
fill = {{ rectangle = [[0.0, {L}], [0.0, {L}]], {EXCLUDE}spacing = {DX} }}
{DROP}"""
DROP = """
[[fluid]]
name = "inner"
rho0 = 1.0
fill = {{ rectangle = [[0.1, 0.3], [0.1, 0.3]], spacing = {DX} }}
"""
STAGES = ("cell_list", "density_rate", "pressure")


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def _scene(component, with_term: bool, two: bool) -> str:
    params = component.params.model_dump(exclude_none=True)
    slot = ("{} = {{ name = \"{}\"{} }}\n".format(component.role, component.name, "".join(
        f", {k} = {_toml(v)}" for k, v in params.items())) if with_term else "")
    return SCENE.format(L=L, DX=DX, SLOT=slot, EXCLUDE="exclude = [[[0.1, 0.3], [0.1, 0.3]]], " if two else "",
                        DROP=DROP.format(DX=DX) if two else "")


def accelerations(component, registry, positions=None, with_term=True, two=True) -> tuple[np.ndarray, np.ndarray]:
    """(positions, accelerations) by particle id of the box, after the density, EOS, the component's passes and
    the accelerations pass at t = 0; ``positions``: put the particles there first (by id)."""
    from quanta.scene import load_scene_text
    from quanta.simulation import Simulation

    sim = Simulation(load_scene_text(_scene(component, with_term, two), "pair_terms.toml", registry=registry))
    ph = sim.phase("sph")
    st = ph.store
    if positions is not None:
        st["x"][...] = positions[st["id"]]
    for stage in ph.stages():
        if stage.run is not None and (stage.name in STAGES or stage.name.startswith("pass_")
                                      or stage.name == "pair_loop"):
            stage.run(0.0)
    order = np.argsort(st["id"])
    return st["x"][order].copy(), st["a"][order].copy(), st["m"][order].copy()


def _jittered(component, registry, two=True):
    x0, _, _ = accelerations(component, registry, with_term=False, two=two)
    rng = np.random.default_rng(7)
    return (x0 + 0.25 * DX * (rng.random(x0.shape) - 0.5)) % L


def _share(component, registry, x, two=True):
    _, a1, m = accelerations(component, registry, x, True, two)
    _, a0, _ = accelerations(component, registry, x, False, two)
    return a1 - a0, m


def check_momentum(component, registry=None):
    x = _jittered(component, registry)
    a, m = _share(component, registry, x)
    total, scale = np.abs((m[:, None] * a).sum(axis=0)), (m[:, None] * np.abs(a)).sum()
    assert scale > 0, f"{component.name}: its terms add nothing to the accelerations of a jittered two-fluid box"
    assert total.max() <= 1e-10 * scale, (f"{component.name}: its forces sum to {total} (N/m) against "
                                          f"{scale:.3g} in all: not equal and opposite pair forces")


def check_uniform(component, registry=None):
    x = _jittered(component, registry)
    scale = np.abs(_share(component, registry, x)[0]).max()
    x0, _, _ = accelerations(component, registry, with_term=False, two=False)
    a, _ = _share(component, registry, x0, two=False)
    assert np.abs(a).max() <= 1e-9 * scale, (f"{component.name}: {np.abs(a).max():.3g} m/s^2 on one fluid at rest "
                                             f"on its lattice (against {scale:.3g} in the two-fluid box)")


def check_invariance(component, registry=None):
    x = _jittered(component, registry)
    a, _ = _share(component, registry, x)
    scale = np.abs(a).max()
    moved, _ = _share(component, registry, (x + np.array([0.3 * DX, 0.7 * DX]) + 0.1) % L)
    assert np.abs(moved - a).max() <= 1e-9 * scale, (f"{component.name}: moved across the periodic box the particles "
                                                    f"feel accelerations {np.abs(moved - a).max():.3g} m/s^2 different")
    c = 0.5 * L
    turned = np.column_stack([c - (x[:, 1] - c), c + (x[:, 0] - c)]) % L  # a quarter turn about the centre
    b, _ = _share(component, registry, turned)
    expect = np.column_stack([-a[:, 1], a[:, 0]])
    assert np.abs(b - expect).max() <= 1e-9 * scale, (f"{component.name}: turned a quarter turn the accelerations "
                                                      f"differ from the turned ones by {np.abs(b - expect).max():.3g}")


def check_all(component, registry=None):
    from quanta.registry import Registry

    registry = registry or Registry()
    check_momentum(component, registry)
    check_uniform(component, registry)
    check_invariance(component, registry)
