"""The core part of a scene: run control, domain, time step, limits (and the body-force slot).

Physics-specific tables (``[sph]``, ``[[fluid]]``, ``[[wall]]``, ...) belong to the
phase plugins that declare them.  Every number is in SI units.
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from ..component import Params

#: an (x, y) pair, written as a TOML array of two numbers
Pair = Annotated[list[float], Field(min_length=2, max_length=2)]
#: [[xmin, xmax], [ymin, ymax]]
Box = Annotated[list[Pair], Field(min_length=2, max_length=2)]


def check_box(box: Box, what: str = "box") -> Box:
    (x0, x1), (y0, y1) = box
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"{what} must be [[xmin, xmax], [ymin, ymax]] with xmax > xmin and ymax > ymin")
    return box


class RunConfig(Params):
    """``[run]``: how long to run and when to write output."""

    end_time: float = Field(gt=0, description="simulated time to run to (s)")
    output_every: float | None = Field(None, gt=0, description="write a frame every this much simulated time (s)")
    output_times: list[float] = Field(default_factory=list, description="extra frame times (s); the time step is cut to land on them")
    output_every_steps: int | None = Field(None, gt=0, description="also write a frame every this many steps")
    history_every: float | None = Field(None, gt=0, description="record the phases' scalar history every this much simulated time (s)")
    history_every_steps: int | None = Field(None, gt=0, description="record the phases' scalar history every this many steps")
    threads: int | None = Field(None, gt=0, description="numba threads (default: all cores)")
    subcycling: Literal["auto", "off"] = Field(
        "auto", description='"auto": a phase whose stable step is more than 2 times smaller than the others\' '
        'sub-cycles inside their step (coupling forces held); "off": every phase takes the smallest step')
    progress: bool = Field(True, description="show a progress bar")

    @model_validator(mode="after")
    def _times(self):
        for t in self.output_times:
            if t < 0:
                raise ValueError(f"output_times must not be negative; got {t} (times after end_time are ignored)")
        return self


class DomainConfig(Params):
    """``[domain]``: the computational box and its periodic axes."""

    box: Box = Field(description="[[xmin, xmax], [ymin, ymax]] (m); particles leaving a non-periodic side stop the run")
    periodic: list[Literal["x", "y"]] = Field(default_factory=list, description="periodic axes")

    @model_validator(mode="after")
    def _box(self):
        check_box(self.box, "box")
        if len(set(self.periodic)) != len(self.periodic):
            raise ValueError("periodic lists an axis twice")
        return self


class TimeStepConfig(Params):
    """``[time_step]``: adaptive step limits (safety factors) or a fixed step."""

    cfl: float = Field(0.25, gt=0, le=2.0, description="dt <= cfl * h / (c + |v|)")
    viscous: float = Field(0.125, gt=0, le=2.0, description="dt <= viscous * h^2 / nu")
    force: float = Field(0.25, gt=0, le=2.0, description="dt <= force * sqrt(h / |a|)")
    fixed: float | None = Field(None, gt=0, description="use this fixed step (s) instead of the adaptive limits")
    max: float | None = Field(None, gt=0, description="upper bound on the adaptive step (s)")


class LimitsConfig(Params):
    """``[limits]``: what counts as a blown-up solution (checked every step)."""

    min_density_ratio: float = Field(0.5, gt=0, description="rho / rho0 below this stops the run")
    max_density_ratio: float = Field(2.0, gt=1, description="rho / rho0 above this stops the run")
    max_mach: float = Field(1.0, gt=0, description="|v| / c0 above this stops the run (weakly compressible flow)")


class CoreConfig(Params):
    run: RunConfig
    domain: DomainConfig
    time_step: TimeStepConfig = Field(default_factory=TimeStepConfig)
    limits: LimitsConfig = Field(default_factory=LimitsConfig)


#: core tables that are slot tables: key -> (role, default component name)
SLOT_KEYS = {"body_force": ("body_force", "uniform")}

CORE_KEYS = tuple(CoreConfig.model_fields) + tuple(SLOT_KEYS)
