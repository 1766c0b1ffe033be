"""The BPM phase: owns the ``[bpm]``, ``[[solid]]`` and ``[[platen]]`` tables of a scene."""
from __future__ import annotations

from quanta.component import Component

from .config import validate_bpm


class BPMPhase(Component):
    """Solids as bonded discs (paper section 1; Potyondy & Cundall 2004)."""

    role = "phase"
    name = "bpm"
    summary = "bonded-particle solids: [bpm] components, [[solid]] sets with groups, [[platen]] walls"
    keys = ("bpm", "solid", "platen")

    @classmethod
    def validate_scene(cls, sub, core, registry, file):
        return validate_bpm(sub, core, registry, file)

    @classmethod
    def build(cls, scene, config):
        from .runtime import BPMRuntime

        return BPMRuntime(scene, config)
