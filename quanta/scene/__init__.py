"""Scenes: a TOML file (or a Python dict of the same shape) validated into a :class:`Scene`."""
from .loader import Scene, apply_overrides, load_scene

__all__ = ["Scene", "load_scene", "apply_overrides"]
