"""Benchmarks: commands that print figures (never tests that assert a wall time).

A plugin returns ``{name: Benchmark(...)}`` from its ``quanta_benchmarks`` hook;
``quanta bench NAME --n ... --threads ...`` runs it and prints the lines it yields.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Iterable


@dataclass
class Benchmark:
    summary: str
    run: Callable[..., Iterable[str]]

    def __call__(self, **options) -> Iterable[str]:
        return self.run(**options)


class StageTimer:
    """Accumulates wall time per named part; ``shares()`` gives fractions."""

    def __init__(self):
        self.totals: dict[str, float] = {}

    def time(self, name: str, fn, *args):
        t0 = time.perf_counter()
        out = fn(*args)
        self.totals[name] = self.totals.get(name, 0.0) + time.perf_counter() - t0
        return out

    def total(self) -> float:
        return sum(self.totals.values())

    def shares(self) -> dict[str, float]:
        tot = self.total() or 1.0
        return {k: v / tot for k, v in self.totals.items()}
