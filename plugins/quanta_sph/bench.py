"""SPH benchmarks: ``quanta bench sph-throughput --n 40000 --threads 2``."""
from __future__ import annotations

import math
import time

import numpy as np

from quanta.bench import Benchmark, StageTimer


def periodic_box_scene(n: int, dx: float = 1.0e-3, c0: float = 10.0) -> dict:
    """A doubly periodic box of about ``n`` water particles (cubic spline, continuity, Tait, laminar)."""
    side = max(4, int(round(math.sqrt(n))))
    L = side * dx
    return {
        "run": {"end_time": 1.0, "progress": False},
        "domain": {"box": [[0.0, L], [0.0, L]], "periodic": ["x", "y"]},
        "sph": {
            "kernel": {"name": "cubic_spline"},
            "density": {"name": "continuity"},
            "eos": {"name": "tait", "c0": c0},
            "viscosity": {"name": "laminar"},
            "h_over_dx": 1.3,
        },
        "fluid": [{"name": "water", "rho0": 1000.0, "nu": 1.0e-6,
                   "fill": {"rectangle": [[0.0, L], [0.0, L]], "spacing": dx}}],
    }


def sph_throughput(n: int = 40000, threads: int | None = None, steps: int = 200):
    import numba

    from quanta.scene import Scene
    from quanta.simulation import Simulation

    if threads:
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    t0 = time.perf_counter()
    sim = Simulation(Scene.from_dict(periodic_box_scene(n), source="<sph-throughput>"))
    ph = sim.phases[0]
    st = ph.store
    rng = np.random.default_rng(0)
    st["v"][:] = rng.normal(0.0, 0.05, size=st["v"].shape)  # stir: 0.5 % of c0, neighbours change
    ph.prime()
    stages = [(s.slot, s.run) for s in sim.plan.stages if s.run is not None]
    part = {"neighbours": "neighbour search", "rates": "pair loop"}
    timer = StageTimer()
    for _ in range(3):  # warm up (compilation happened in prime)
        dt = sim.stable_dt()
        for _slot, run in stages:
            run(dt)
    setup = time.perf_counter() - t0
    for k in range(steps):
        dt = timer.time("rest", sim.stable_dt)
        for slot, run in stages:
            timer.time(part.get(slot, "rest"), run, dt)
        timer.time("rest", ph.check, k + 1, 0.0)
    wall = timer.total()
    rate = st.n * steps / wall
    shares = timer.shares()
    yield f"particles: {st.n}  steps: {steps}  threads: {numba.get_num_threads()}  (set-up incl. compile {setup:.2f} s)"
    yield f"particle-steps/s: {rate:.4g}"
    yield "time share: " + ", ".join(f"{k} {shares.get(k, 0.0):.1%}" for k in ("neighbour search", "pair loop", "rest"))
    yield f"wall time per step: {wall / steps * 1e3:.3f} ms"


BENCHMARKS = {
    "sph-throughput": Benchmark(
        "SPH cycle (cubic spline, continuity, Tait, laminar) on a periodic box: particle-steps/s and time shares",
        sph_throughput),
}
