"""Recipes per flow class (docs/recipes.md): the warnings on combinations measured to fail, and the
Taylor-Green measurement behind them (-m validation)."""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import load_example
from quanta.scene import load_scene
from quanta.simulation import Simulation

ROOT = Path(__file__).resolve().parents[2]
TG = ROOT / "examples/taylor_green/scene.toml"


def _notes(scene, *overrides):
    return [n for n in Simulation(load_scene(scene, overrides=list(overrides))).notes if n.startswith("warning")]


def test_the_recipe_and_the_examples_get_no_warning():
    for scene in (
        TG,
        ROOT / "examples/cavity/re100.toml",
        ROOT / "examples/lock_exchange/scene.toml",
        ROOT / "examples/shock_tube/scene.toml",
    ):
        assert _notes(scene) == [], scene


def test_combinations_measured_to_fail_are_warned():
    (w,) = _notes(TG, "sph.h_over_dx=1.3")
    assert "wendland_c2" in w and "h_over_dx = 1.3" in w and "use h_over_dx = 2" in w
    (w,) = _notes(
        TG,
        'sph.eos={name = "linear", c0 = 10.0, background_pressure = 100.0}',
        'fluid.0.pressure="100.0 - 0.25*(cos(4*pi*x) + cos(4*pi*y))"',
    )
    assert "background pressure" in w and "set background_pressure = 0" in w
    (w,) = _notes(TG, 'sph.density={name = "summation"}', "sph.density_diffusion=", "sph.shifting=")
    assert "summation density without particle shifting" in w
    # with walls the same background pressure is the usual choice (the lock exchange): not warned
    assert _notes(ROOT / "examples/lock_exchange/scene.toml") == []


def _compare():
    return load_example("taylor_green")


@pytest.mark.validation
def test_taylor_green_recipe_holds_and_the_warned_paths_fail(tmp_path):
    """docs/recipes.md: the recipe keeps the vortices (L1 2.2 % at t = 1 s measured), summation density
    alone and a background pressure destroy them."""
    from quanta.workflows.study import Case, run_study

    cmp = _compare()
    cases = [
        Case("recipe", ["run.end_time=1.0"]),
        Case("summation", ["run.end_time=1.0"] + cmp.RECIPES["summation density, nothing else"]),
        Case("background", ["run.end_time=1.0"] + cmp.RECIPES["recipe + background pressure rho0 c0^2"]),
    ]
    recipe, summation, background = run_study(TG, cases, tmp_path, errors=cmp.errors, report=lambda *_: None)
    assert recipe.errors["L1 velocity at end"] <= 0.03
    assert abs(recipe.errors["decay of max speed"]) <= 0.03
    for bad in (summation, background):
        assert not bad.stable or bad.errors["L1 velocity at end"] >= 0.2


SCHEME = ("density", "density_diffusion", "pressure_gradient", "shifting", "energy", "heat", "smoothing_length")


def _defaults(scene, drop):
    """The scene with the slots ``drop`` left out: (its flow class, the slots filled in, the note)."""
    sim = Simulation(load_scene(scene, overrides=[f"sph.{slot}=" for slot in drop]))
    cfg = sim.phase("sph").cfg
    return cfg.flow_class, cfg.chosen, [n for n in sim.notes if n.startswith("defaults:")]


@pytest.mark.parametrize(
    "example,drop,flow_class",
    [
        ("cavity/re100.toml", ("density", "shifting"), "confined"),
        ("taylor_green/scene.toml", ("density", "density_diffusion", "shifting"), "unbounded shear"),
        ("dam_break_block/scene.toml", ("density", "density_diffusion"), "free surface"),
        ("lock_exchange/scene.toml", ("density", "density_diffusion", "pressure_gradient"), "several fluids"),
        ("shock_tube/scene.toml", ("density", "energy", "heat", "smoothing_length", "viscosity"), "compressible gas"),
    ],
)
def test_a_scene_naming_only_kernel_and_eos_gets_its_class_recipe(example, drop, flow_class):
    """Each example's own scheme is its class's recipe: dropping the scheme slots gives them back."""
    scene = ROOT / "examples" / example
    got_class, chosen, notes = _defaults(scene, drop)
    assert got_class == flow_class
    own = load_scene(scene).raw["sph"]
    for slot in drop:
        assert chosen[slot]["name"] == own[slot]["name"], slot
        assert all(chosen[slot].get(k) == v for k, v in own[slot].items() if k in chosen[slot]), slot
    (note,) = notes
    assert f"flow class, {flow_class!r}" in note and all(f"{slot} = " in note for slot in drop)


def test_a_droplet_in_a_box_periodic_all_round_has_a_free_surface():
    """Periodic on both axes with no walls, but the fluid does not fill the box: not an unbounded shear
    flow (whose recipe shifts particles, measured to throw surface particles out), a free surface."""
    drop = [
        "sph.density=",
        "sph.density_diffusion=",
        "sph.shifting=",
        "fluid.fluid.fill={circle = {centre = [0.5, 0.5], radius = 0.25}, spacing = 0.02}",
        "fluid.fluid.velocity=[0.0, 0.0]",
    ]
    sim = Simulation(load_scene(ROOT / "examples/taylor_green/scene.toml", overrides=drop))
    cfg = sim.phase("sph").cfg
    assert cfg.flow_class == "free surface" and "shifting" not in cfg.chosen


def test_naming_a_scheme_slot_keeps_the_scene_as_written():
    cls, chosen, notes = _defaults(ROOT / "examples/cavity/re100.toml", ("shifting",))
    assert (cls, chosen, notes) == (None, {}, [])
    cls, chosen, notes = _defaults(ROOT / "examples/cavity/re100.toml", ())
    assert (cls, chosen, notes) == (None, {}, [])


FC = ROOT / "examples/flow_classes"


def test_morris_walls_holding_a_weight_are_warned():
    (w,) = _notes(FC / "hydrostatic.toml", 'wall.tank.model={name="morris"}')
    assert "holds the fluid's weight" in w and 'name = "adami"' in w
    # the examples' own walls: Adami under gravity; Morris beside a body force along the walls (Poiseuille)
    for scene in ("hydrostatic", "two_layer", "couette", "sound_pulse"):
        assert _notes(FC / f"{scene}.toml") == [], scene
    assert _notes(ROOT / "examples/poiseuille/scene.toml") == []


def test_shifting_with_a_free_surface_is_warned():
    (w,) = _notes(FC / "hydrostatic.toml", 'sph.shifting={name="shifting", coefficient=0.25}')
    assert "shifting with a free surface" in w
    assert _notes(ROOT / "examples/cavity/re100.toml") == []  # shifting, confined: not warned


def test_several_fluids_without_their_recipe_are_warned():
    (w,) = _notes(
        FC / "two_layer.toml",
        'sph.density={name="multiphase_continuity"}',
        'sph.density_diffusion={name="delta_sph", delta=0.1}',
    )
    assert "symmetric pressure gradient" in w and "colagrossi_landrini" in w
    (w,) = _notes(
        FC / "two_layer.toml",
        'sph.density={name="multiphase_continuity"}',
        'sph.pressure_gradient={name="colagrossi_landrini"}',
    )
    assert "without density diffusion" in w
    assert _notes(ROOT / "examples/lock_exchange/scene.toml") == []


def _flow_classes():
    return load_example("flow_classes")


def test_start_up_couette_with_the_confined_defaults(tmp_path):
    """The bare Couette scene (defaults: summation + shifting) against the exact series, to t = 1 s
    (measured: L1 of u 1.03 % at t = 0.25 s, 0.80 % at 1 s)."""
    from quanta.workflows.study import Case, run_case

    o = run_case(FC / "couette.toml", Case("couette", ["run.end_time=1.0"]), tmp_path / "couette.h5")
    e = _flow_classes().errors(o.path)
    assert o.stable and e["worst L1 u"] < 0.015 and e["L1 u at t = 1"] < 0.01, e


@pytest.mark.validation
def test_every_flow_class_default_on_its_exact_case(tmp_path):
    """examples/flow_classes: each bare scene with its class's default scheme against its exact solution
    (measured: Couette 1.03 % worst L1 of u; column at rest 0.78 % L1 of p, speeds 0.35 % of sqrt(g H);
    two layers 6.4 %, 2.0 %; sound pulse speed +0.51 %, 91 % of the peak kept)."""
    rows = {name: e for name, o, e in _flow_classes().run_all(tmp_path)}
    assert rows["couette"]["worst L1 u"] < 0.015
    assert rows["hydrostatic"]["L1 p (mean, second half)"] < 0.015
    assert rows["hydrostatic"]["max speed / sqrt(g H) (second half)"] < 0.01
    assert abs(rows["hydrostatic"]["floor p / (g M / W) - 1 (second half)"]) < 0.003  # the column's weight
    assert rows["two_layer"]["L1 p (mean, second half)"] < 0.10
    assert rows["two_layer"]["max speed / sqrt(g H) (second half)"] < 0.05
    assert abs(rows["sound_pulse"]["speed error"]) < 0.015 and rows["sound_pulse"]["peak kept"] > 0.85
