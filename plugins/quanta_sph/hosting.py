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
#: what velocity boundary particles show the fluid's viscous terms (artificial viscosity included), by name,
#: and its code in the wall set's parameter row (:func:`quanta_sph.walls.carried_state`); "normal" is the body's
#: own there, the pair taking only the normal part (:func:`quanta_sph.walls.carried_slip`, offsets from move)
WALL_VELOCITIES = {"body": 0.0, "no_slip": 1.0, "free_slip": 2.0, "normal": 0.0}
#: whose acceleration extrapolates the fluid's pressure to a boundary particle, by name, and its code there
PRESSURE_EXTRAPOLATIONS = {"body": 0.0, "fluid": 1.0}


class BoundaryHost:
    """A fluid set of an SPH phase, as a host of boundary particles."""

    def __init__(self, phase, fluid: str):
        self.phase, self.fluid = phase, fluid

    def add(
        self,
        name: str,
        x,
        volume,
        wall_velocity: str | bool = "no_slip",
        clamp_negative: bool = False,
        pressure_extrapolation: str = "body",
    ) -> CarriedBoundary:
        """Place boundary particles (at set-up, before the run): ``x`` (k, 2) positions (m), ``volume`` (k,) their
        areas (m^2 per m of thickness); ``wall_velocity``, the velocity they show the fluid's viscous terms (the
        artificial viscosity's too): ``"no_slip"`` 2 v_w - <v_f>; ``"free_slip"`` the fluid's own tangential
        velocity <v_f>_t with the body's normal one (no shear, no flow through); ``"body"`` their own velocity
        v_w (True and False, as before 0.2, are ``"no_slip"`` and ``"body"``); ``"normal"``: each pair sees only
        the fluid's velocity relative to the body along the body's normal at the fluid particle (no shear, and a
        fluid sliding round a curved body feels none; :meth:`CarriedBoundary.move` then needs the centres); ``clamp_negative``: their
        pressure is kept at or above the fluid's reference pressure (no suction, as a free-surface tank's walls;
        off: a wake's suction acts on the body); ``pressure_extrapolation``: p_w = sum (p_f + rho_f (g - a) . (x_w -
        x_f)) W / sum W with a the body's acceleration at the particle (``"body"``, Adami 2012: a fluid that moves
        with the wall) or each fluid neighbour's own (``"fluid"``: a fluid sliding along a curved wall, whose
        pressure rises away from it; its pressure above the fluid's zero-density pressure kept within a factor 2 of
        sum p_f W / sum W's). They are output as a set ``name``."""
        if isinstance(wall_velocity, bool):
            wall_velocity = "no_slip" if wall_velocity else "body"
        if wall_velocity not in WALL_VELOCITIES:
            raise ValueError(f"wall_velocity {wall_velocity!r}: choose {', '.join(map(repr, WALL_VELOCITIES))}")
        if pressure_extrapolation not in PRESSURE_EXTRAPOLATIONS:
            raise ValueError(
                f"pressure_extrapolation {pressure_extrapolation!r}: choose "
                f"{', '.join(map(repr, PRESSURE_EXTRAPOLATIONS))}"
            )
        x = np.asarray(x, np.float64).reshape(-1, 2)
        volume = np.asarray(volume, np.float64).reshape(-1)
        first = not any(s.kind == "wall" and (s.meta or {}).get("fluid") == self.fluid for s in self.phase.store.sets)
        ids = self.phase.add_carried(
            self.fluid,
            name,
            x,
            volume,
            WALL_VELOCITIES[wall_velocity],
            clamp_negative,
            PRESSURE_EXTRAPOLATIONS[pressure_extrapolation],
        )
        return CarriedBoundary(self.phase, self.fluid, name, ids, normal=wall_velocity == "normal", pushes=first)


class CarriedBoundary:
    """Boundary particles a fluid set hosts for an owner; rows follow the order they were given in. The owner
    moves them (:meth:`move`), hands :meth:`push` to the fluid through its view's ``add_force`` and takes
    :meth:`reaction` itself: equal and opposite forces, held over the same step."""

    def __init__(self, phase, fluid: str, name: str, ids: np.ndarray, normal: bool = False, pushes: bool = True):
        self.phase, self.fluid, self.name, self.ids = phase, fluid, name, ids
        self.normal = normal  # wall_velocity "normal": move() takes each particle's centre of curvature
        #: the fluid's pair loop sums one push per fluid particle from all the sets of boundary particles it hosts:
        #: the first set placed hands it over, the others hand over none (the total is then given once)
        self.pushes = pushes

    @property
    def n(self) -> int:
        return int(self.ids.shape[0])

    def move(self, x: np.ndarray, v: np.ndarray, a: np.ndarray, centre: np.ndarray | None = None) -> None:
        """Where they are at the end of the step now starting (m), their velocity (m/s) and acceleration
        (m/s^2): the fluid's next pair loop sees them there; ``centre`` (k, 2) the centre of curvature of the
        body's surface at each (a disc's centre, m), needed with wall_velocity "normal"."""
        st = self.phase.store
        rows = self.phase.rows_of(self.ids)
        st["x"][rows] = x
        st["v"][rows] = v
        st["a_wall"][rows] = a
        if self.normal:
            if centre is None:
                raise ValueError(f'{self.name}: wall_velocity "normal" needs the bodies\' centres in move()')
            st["o_wall"][rows] = np.asarray(x) - np.asarray(centre)

    def positions(self) -> np.ndarray:
        """(k, 2) where they are now (m; on a periodic axis the fluid phase may have wrapped them)."""
        return self.phase.store["x"][self.phase.rows_of(self.ids)].copy()

    def reaction(self) -> np.ndarray:
        """(k, 2) force (N per m of thickness) the fluid exerts on each of them, from the fluid's last pair loop."""
        return self.phase.store["f_react"][self.phase.rows_of(self.ids)].copy()

    def push(self) -> tuple[np.ndarray, np.ndarray]:
        """``(ids, forces (n, 2) N/m)`` on every particle of the fluid set from the boundary particles it hosts,
        from the same pair loop: minus the sum of :meth:`reaction` (to round-off). A fluid may host several sets
        (a rigid cylinder's and a flag's, each its own law): the pair loop sums their pushes together, so the first
        set placed gives the whole push and the others zeros, and the sum over all the sets' reactions is still
        minus the fluid's."""
        st = self.phase.store
        rows = self.phase._set_rows(self.fluid)
        if not self.pushes:
            return st["id"][rows].copy(), np.zeros((rows.shape[0], 2))
        return st["id"][rows].copy(), st["m"][rows, None] * st["a_carried"][rows]
