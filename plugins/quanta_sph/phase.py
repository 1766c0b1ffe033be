"""The SPH phase: owns the ``[sph]``, ``[[fluid]]`` and ``[[wall]]`` tables of a scene."""
from __future__ import annotations

from quanta.component import Component

from .config import validate_sph


class SPHPhase(Component):
    """Weakly compressible SPH fluids with boundary particles (paper section 2)."""

    role = "phase"
    name = "sph"
    summary = "weakly compressible SPH: [sph] components, [[fluid]] sets, [[wall]] sets"
    keys = ("sph", "fluid", "wall")

    @classmethod
    def validate_scene(cls, sub, core, registry, file):
        return validate_sph(sub, core, registry, file)

    @classmethod
    def build(cls, scene, config):
        from .runtime import SPHRuntime

        return SPHRuntime(scene, config)
