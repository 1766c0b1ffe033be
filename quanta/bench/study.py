"""Run-time-against-error studies: run one scene under several sets of overrides.

``run_study(scene, cases, errors=...)`` runs each :class:`Case` (a label, ``--set``
overrides and free-form metadata such as the spacing), times it (numba compilation of a
new component combination included), and measures its errors with an example's
``errors(run_file)``; the compare scripts of the examples and ``quanta stability`` use it.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import QuantaError, SimulationError


@dataclass
class Case:
    label: str
    overrides: list = field(default_factory=list)
    meta: dict = field(default_factory=dict)


@dataclass
class Outcome:
    case: Case
    path: Path
    particles: int = 0
    steps: int = 0
    wall: float = 0.0
    stable: bool = True
    message: str = ""
    errors: dict = field(default_factory=dict)


def run_case(scene, case: Case, out: Path, errors=None) -> Outcome:
    """Run ``scene`` with the case's overrides into ``out``; a blow-up or a refused scene is
    recorded in the outcome (``stable = False`` and the message), not raised."""
    from ..scene import load_scene
    from ..simulation import Simulation

    outcome = Outcome(case, Path(out))
    t0 = time.perf_counter()
    sim = None
    try:
        sim = Simulation(load_scene(scene, overrides=list(case.overrides) + ["run.progress=false"]))
        outcome.particles = sum(ph.store.n for ph in sim.phases)
        res = sim.run(output=out, progress=False)
        outcome.steps = res.steps
    except SimulationError as exc:
        outcome.stable = False
        outcome.message = str(exc).split(". Usual causes")[0]
        outcome.steps = sim.step if sim is not None else 0
    except QuantaError as exc:
        outcome.stable = False
        outcome.message = f"refused: {exc}"
    outcome.wall = time.perf_counter() - t0
    if outcome.stable and errors is not None:
        outcome.errors = errors(out)
    return outcome


def run_study(scene, cases, outdir, errors=None, report=print) -> list[Outcome]:
    """Run every case into ``outdir`` (one file each); ``report`` gets a line per finished case."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    outcomes = []
    for k, case in enumerate(cases):
        outcome = run_case(scene, case, outdir / f"case{k:02d}.h5", errors)
        outcomes.append(outcome)
        if report is not None:
            state = "" if outcome.stable else f" ({outcome.message})"
            report(f"{case.label}: {outcome.particles} particles, {outcome.steps} steps, {outcome.wall:.1f} s{state}")
    return outcomes
