"""Triggers say WHEN an observer or writer runs: every N steps, every T seconds of
simulated time, or at listed times.  Time triggers also tell the run loop the next
time it must land on exactly (the step is cut to reach it)."""
from __future__ import annotations

import math


class Trigger:
    def due(self, step: int, time: float) -> bool:  # pragma: no cover - interface
        raise NotImplementedError

    def next_time(self, time: float) -> float:
        """The next simulated time after ``time`` this trigger fires at (inf if none)."""
        return math.inf

    def next_step(self, step: int) -> float:
        """The next step number after ``step`` this trigger fires at (inf if none)."""
        return math.inf


_EPS = 1e-9


class EverySteps(Trigger):
    def __init__(self, n: int):
        self.n = int(n)

    def due(self, step, time):
        return step % self.n == 0

    def next_step(self, step):
        return (step // self.n + 1) * self.n


class EveryTime(Trigger):
    def __init__(self, interval: float, start: float = 0.0):
        self.interval = float(interval)
        self.start = float(start)

    def _k(self, time):
        return (time - self.start) / self.interval

    def due(self, step, time):
        k = self._k(time)
        return abs(k - round(k)) < _EPS * max(1.0, abs(k))

    def next_time(self, time):
        k = math.floor(self._k(time) + _EPS * max(1.0, abs(self._k(time)))) + 1
        return self.start + k * self.interval


class AtTimes(Trigger):
    def __init__(self, times):
        self.times = sorted(float(t) for t in times)

    def due(self, step, time):
        return any(abs(time - t) <= _EPS * max(1.0, abs(t)) for t in self.times)

    def next_time(self, time):
        for t in self.times:
            if t > time + _EPS * max(1.0, abs(t)):
                return t
        return math.inf


class AnyOf(Trigger):
    def __init__(self, *triggers):
        self.triggers = [t for t in triggers if t is not None]

    def due(self, step, time):
        return any(t.due(step, time) for t in self.triggers)

    def next_time(self, time):
        return min((t.next_time(time) for t in self.triggers), default=math.inf)

    def next_step(self, step):
        return min((t.next_step(step) for t in self.triggers), default=math.inf)
