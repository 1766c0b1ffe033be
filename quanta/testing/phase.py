"""Conformance checks for phases (role ``phase``), a role the core itself defines.

A phase owns its scene tables (``keys``), checks them (``validate_scene``) and builds
its runtime from them (``build``); the core drives it without knowing its physics.
"""
from __future__ import annotations


def check_phase(phase, registry=None) -> None:
    """A phase declares its scene keys and can validate and build."""
    assert phase.keys and all(isinstance(k, str) for k in phase.keys), f"{phase.name}: no scene keys"
    assert callable(getattr(phase, "validate_scene", None)) and callable(getattr(phase, "build", None))


def check_all(phase, registry=None) -> None:
    check_phase(phase, registry)
