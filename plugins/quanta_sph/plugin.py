"""quanta's built-in SPH physics, registered through the ``quanta`` entry point like any plugin."""
from __future__ import annotations

from quanta import hookimpl

from .boundaries import Periodic
from .density import Continuity, Summation
from .eos import Linear, Tait
from .forces import UniformBodyForce
from .kernels import CubicSpline, Gaussian, Quintic, WendlandC2
from .phase import SPHPhase
from .viscosity import XSPH, Artificial, Laminar
from .walls import MorrisWall, RepulsiveWall


@hookimpl
def quanta_components():
    return [SPHPhase, CubicSpline, Gaussian, Quintic, WendlandC2, Continuity, Summation, Tait, Linear, Laminar, Artificial, XSPH, MorrisWall, RepulsiveWall,
            UniformBodyForce, Periodic]


@hookimpl
def quanta_benchmarks():
    from .bench import BENCHMARKS

    return BENCHMARKS
