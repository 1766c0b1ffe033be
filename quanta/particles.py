"""Particle storage: a struct of arrays.

A :class:`ParticleStore` holds the particles of one phase (several named sets in one
contiguous store, so that one cell list serves neighbours within and across sets).
Fields are allocated only when a component of the scene declares that it needs
them (:meth:`ParticleStore.add_field`).  Each particle carries a global ``id`` and
the index ``set`` of the named set it belongs to.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .neighbors import take_rows


@dataclass
class FieldSpec:
    name: str
    shape: tuple = ()           # per-particle shape: () scalar, (2,) vector
    dtype: type = np.float64
    doc: str = ""


@dataclass
class SetInfo:
    """A named particle set: its index, kind (e.g. "fluid", "wall") and the fields it writes."""

    name: str
    index: int
    kind: str
    output_fields: tuple = ()
    meta: dict = field(default_factory=dict)


class ParticleStore:
    """Struct-of-arrays storage for ``n`` particles."""

    def __init__(self, n: int):
        self.n = int(n)
        self.arrays: dict[str, np.ndarray] = {}
        self.specs: dict[str, FieldSpec] = {}
        self._buffers: dict[str, np.ndarray] = {}
        self.sets: list[SetInfo] = []

    def add_field(self, spec: FieldSpec, value=0) -> np.ndarray:
        if spec.name in self.arrays:
            return self.arrays[spec.name]
        arr = np.empty((self.n,) + tuple(spec.shape), dtype=spec.dtype)
        arr[...] = value
        self.arrays[spec.name] = arr
        self.specs[spec.name] = spec
        return arr

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def __contains__(self, name: str) -> bool:
        return name in self.arrays

    def permute(self, order: np.ndarray, names) -> None:
        """Reorder the named fields so that new row i is old row ``order[i]``."""
        for name in names:
            src = self.arrays[name]
            buf = self._buffers.get(name)
            if buf is None or buf.shape != src.shape:
                buf = np.empty_like(src)
            take_rows(src, order, buf)
            self.arrays[name] = buf
            self._buffers[name] = src

    def set_mask(self, index: int) -> np.ndarray:
        return self.arrays["set"] == index

    def snapshot(self, names) -> dict[str, np.ndarray]:
        return {k: self.arrays[k].copy() for k in names}

    def nbytes(self) -> int:
        return sum(a.nbytes for a in self.arrays.values())
