"""The SPH phase's ``"boundary_particles"`` capability: boundary particles of a fluid set carried by
another phase's bodies (a coupling law's, e.g. ``quanta_coupling``'s ``boundary_particles``).

A law that declares ``needs = ("boundary_particles",)`` gets, from ``view.capability("boundary_particles")``
of a fluid set's view, a :class:`BoundaryHost`; :meth:`BoundaryHost.add` places the particles and returns
a :class:`CarriedBoundary`, through which the law moves them and reads the pair forces of the fluid's last
pair loop. The fluid phase treats them as its own extrapolated (Adami) walls, with the owner's acceleration
in the extrapolation (:class:`quanta_sph.walls.CarriedWall`). Found by protocol: neither the core nor the
coupling plugin imports this module.
"""
from __future__ import annotations

import numpy as np

#: the capability's name, as a law's ``needs`` and ``ParticleView.capability`` spell it
CAPABILITY = "boundary_particles"


class BoundaryHost:
    """A fluid set of an SPH phase, as a host of boundary particles."""

    def __init__(self, phase, fluid: str):
        self.phase, self.fluid = phase, fluid

    def add(self, name: str, x, volume, no_slip: bool = True, clamp_negative: bool = False) -> "CarriedBoundary":
        """Place boundary particles (at set-up, before the run): ``x`` (k, 2) positions (m), ``volume`` (k,) their
        areas (m^2 per m of thickness); ``no_slip``: in the viscous terms they show the fluid the no-slip
        velocity 2 v_w - <v_f>, else their own velocity; ``clamp_negative``: their pressure is kept at or above
        the fluid's reference pressure (no suction, as a free-surface tank's walls; off: a wake's suction acts
        on the body). They are output as a set ``name``."""
        x = np.asarray(x, np.float64).reshape(-1, 2)
        volume = np.asarray(volume, np.float64).reshape(-1)
        ids = self.phase.add_carried(self.fluid, name, x, volume, no_slip, clamp_negative)
        return CarriedBoundary(self.phase, self.fluid, name, ids)


class CarriedBoundary:
    """Boundary particles a fluid set hosts for an owner; rows follow the order they were given in. The owner
    moves them (:meth:`move`), hands :meth:`push` to the fluid through its view's ``add_force`` and takes
    :meth:`reaction` itself: equal and opposite forces, held over the same step."""

    def __init__(self, phase, fluid: str, name: str, ids: np.ndarray):
        self.phase, self.fluid, self.name, self.ids = phase, fluid, name, ids

    @property
    def n(self) -> int:
        return int(self.ids.shape[0])

    def move(self, x: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        """Where they are at the end of the step now starting (m), their velocity (m/s) and acceleration
        (m/s^2): the fluid's next pair loop sees them there."""
        st = self.phase.store
        rows = self.phase.rows_of(self.ids)
        st["x"][rows] = x
        st["v"][rows] = v
        st["a_wall"][rows] = a

    def positions(self) -> np.ndarray:
        """(k, 2) where they are now (m; on a periodic axis the fluid phase may have wrapped them)."""
        return self.phase.store["x"][self.phase.rows_of(self.ids)].copy()

    def reaction(self) -> np.ndarray:
        """(k, 2) force (N per m of thickness) the fluid exerts on each of them, from the fluid's last pair loop."""
        return self.phase.store["f_react"][self.phase.rows_of(self.ids)].copy()

    def push(self) -> tuple[np.ndarray, np.ndarray]:
        """``(ids, forces (n, 2) N/m)`` on every particle of the fluid set from all these boundary particles,
        from the same pair loop: minus the sum of :meth:`reaction` (to round-off)."""
        st = self.phase.store
        rows = self.phase._set_rows(self.fluid)
        return st["id"][rows].copy(), st["m"][rows, None] * st["a_carried"][rows]
