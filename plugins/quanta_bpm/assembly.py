"""A disc assembly with bonds, contacts and rigid walls, stepped by the compiled kernels.

Used by the BPM phase (the scene's solids) and by the genesis procedure (packing in a
vessel).  Arrays are plain NumPy; the per-step work is four compiled calls:
``bin`` (cell list), ``bond_forces``, ``particle_forces`` (gather), and the two
half-kicks of the velocity-Verlet (KDK) integrator, whose second half is implicit in
the damping so that the stored velocity is the on-time one.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np

import quanta.neighbors
from quanta.compile import Loops, compile_module, serial_source
from quanta.neighbors import CellGrid

from . import kernels as K

#: contact slots per particle (a disc in a 2-D packing touches at most about 7 others)
SLOTS = 12

#: assemblies of fewer discs than this step with :func:`serial_kernels`: at 120 discs two threads gain
#: 8 % over one (4.3 against 4.0 M particle-steps/s, ``quanta bench bpm-throughput``), and numba's
#: parallel loops cost about 2.4 s more to compile each (6 s of a coupled example's cold start, where
#: the solid is one disc or a hundred)
SERIAL_BELOW = 500


@functools.cache
def serial_kernels():
    """:mod:`quanta_bpm.kernels` compiled without ``parallel=True`` (its own source through
    :func:`quanta.compile.serial_source` and :func:`quanta.compile.compile_module`, so it is cached as a module
    of its own)."""
    source = Path(K.__file__).read_text(encoding="utf-8")
    return compile_module(serial_source(source), depends_on=(K, quanta.neighbors), prefix="quanta_bpm_serial")


def kernels_for(n: int, serial: bool | None = None):
    """The kernels module an assembly of ``n`` discs steps with: serial below :data:`SERIAL_BELOW`
    unless ``serial`` says otherwise."""
    return serial_kernels() if (n < SERIAL_BELOW if serial is None else serial) else K


_BOND_CONST = ("knA", "ksA", "kr", "area", "zsec", "sig_c", "tau_c", "d0", "ai", "aj", "phi0", "th0i", "th0j")
_BOND_STATE = ("fn", "fs", "mb", "sig", "tau", "fx", "fy", "mi", "mj", "tbreak")


class Bonds:
    """Bonds as arrays: ends ``i``, ``j`` (particle rows), constants, state and forces."""

    def __init__(self, i, j, consts: dict, x, th, r):
        self.i = np.ascontiguousarray(i, np.int64)
        self.j = np.ascontiguousarray(j, np.int64)
        nb = self.i.shape[0]
        self.n = nb
        d = x[self.j] - x[self.i]
        d0 = np.hypot(d[:, 0], d[:, 1]) if nb else np.zeros(0)
        ri, rj = r[self.i], r[self.j]
        gap = d0 - ri - rj
        self.c = {k: np.ascontiguousarray(consts[k], np.float64) for k in _BOND_CONST[:7]}
        self.c["d0"] = d0
        self.c["ai"] = ri + 0.5 * gap  # arms to the contact point, a_i + a_j = D0
        self.c["aj"] = rj + 0.5 * gap
        # math.atan2 (the C library's), not np.arctan2: numpy's runs its own SIMD code on AVX-512 CPUs, a few ulp
        # off the C library's, and the rock tests' fracture changes with one ulp in phi0 (docs/reproducibility.md)
        self.c["phi0"] = np.fromiter(map(math.atan2, d[:, 1], d[:, 0]), np.float64, count=nb)
        self.c["th0i"] = th[self.i].copy()
        self.c["th0j"] = th[self.j].copy()
        self.R = np.asarray(consts["R"], np.float64)
        self.contact = np.ascontiguousarray(consts["contact"], np.int8)
        self.state = np.zeros(nb, np.int8)
        self.s = {k: np.zeros(nb) for k in _BOND_STATE}
        self.s["tbreak"][:] = np.nan
        self.xbreak = np.full((nb, 2), np.nan)

    @classmethod
    def empty(cls):
        z = np.zeros(0)
        consts = {k: z for k in _BOND_CONST[:7]} | {"R": z, "contact": np.zeros(0, np.int8)}
        return cls(np.zeros(0, np.int64), np.zeros(0, np.int64), consts, np.zeros((0, 2)), z, z)


class Assembly:
    """Discs (positions, radii, masses) with optional bonds and walls.

    Args:
        x: (n, 2) positions (m); r: (n,) radii (m); m, inertia: (n,) mass (kg), moment of inertia (kg m^2).
        box: the cell-grid box [[xmin, xmax], [ymin, ymax]] (m); particles outside it are
            still found (clamped to the border cells) but a phase treats leaving it as an error.
        kn, ks, mu: the contact law (N/m, N/m, -).
        cell: the cell-grid spacing (m); default 1.05 x the largest diameter (cells must hold
            every disc that can touch, so give it when the radii will grow).
        serial: step with the serial copy of the kernels (default: below :data:`SERIAL_BELOW` discs).
    """

    @property
    def k(self):
        return self._k if self.loops is None else self.loops.module

    def __init__(self, x, r, m, inertia, box, kn, ks, mu, cell=None, serial: bool | None = None):
        n = x.shape[0]
        self.n = n
        #: the compiled loops (:attr:`k`): :mod:`quanta_bpm.kernels` or its serial copy (same source, same
        #: results); a large assembly whose parallel loops are not yet cached starts on the serial copy
        #: (:class:`quanta.compile.Loops`)
        self.loops = Loops(K, serial_kernels) if serial is None and n >= SERIAL_BELOW else None
        self._k = kernels_for(n, serial) if self.loops is None else None
        self.x = np.ascontiguousarray(x, np.float64)
        self.r = np.ascontiguousarray(r, np.float64)
        self.m = np.ascontiguousarray(m, np.float64)
        self.inertia = np.ascontiguousarray(inertia, np.float64)
        self.v = np.zeros((n, 2))
        self.th = np.zeros(n)
        self.om = np.zeros(n)
        self.F = np.zeros((n, 2))
        self.M = np.zeros(n)
        self.fext = np.zeros((n, 2))
        self.mext = np.zeros(n)
        self.vpres = np.zeros((n, 2))
        self.motion = np.zeros(n, np.int8)
        self.kt = np.zeros(n)
        self.krot = np.zeros(n)
        self.fmag = np.zeros(n)
        self.kn, self.ks, self.mu = float(kn), float(ks), float(mu)
        self.cj = np.full((n, SLOTS), -1, np.int64)
        self.cs = np.zeros((n, SLOTS))
        self._cj = self.cj.copy()
        self._cs = self.cs.copy()
        self.grid = CellGrid(box, cell if cell is not None else (2.0 * float(self.r.max()) * 1.05 if n else 1.0))
        self.order = np.empty(n, np.int64)
        self.set_walls(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2)))
        self.set_bonds(Bonds.empty())
        self.worst = 0
        self.alpha = 0.0
        self.visc = 0.0
        self.beta = 0.0
        self.time = 0.0
        self.new_breaks = 0

    # -- set-up ------------------------------------------------------------------------
    def set_mass(self, m, inertia):
        self.m = np.ascontiguousarray(m, np.float64)
        self.inertia = np.ascontiguousarray(inertia, np.float64)
        self.update_inverse()

    def update_inverse(self):
        free = self.motion == K.FREE
        self.inv_m = np.where(free, 1.0 / np.where(self.m > 0, self.m, 1.0), 0.0)
        self.inv_i = np.where(free, 1.0 / np.where(self.inertia > 0, self.inertia, 1.0), 0.0)

    def set_walls(self, points, normals, kn, velocity, zeta=None):
        """Rigid straight walls (platens): a point, the unit normal into the material, kn (N/m), velocity (m/s),
        and the damping ratio of a normal dashpot (-; none: elastic)."""
        self.wp = np.ascontiguousarray(points, np.float64).reshape(-1, 2)
        self.wn = np.ascontiguousarray(normals, np.float64).reshape(-1, 2)
        self.wkn = np.ascontiguousarray(kn, np.float64).reshape(-1)
        self.wv = np.ascontiguousarray(velocity, np.float64).reshape(-1, 2)
        self.wzeta = np.zeros(self.wkn.shape[0]) if zeta is None else np.ascontiguousarray(zeta, np.float64).reshape(-1)
        self.fwall = np.zeros((self.wp.shape[0], self.n, 2))

    def set_bonds(self, bonds: Bonds):
        self.bonds = bonds
        self.bstart, self.bidx, self.bside = self.k.build_bond_csr(self.n, bonds.i, bonds.j)

    def set_damping(self, alpha: float, visc: float, beta: float = 0.0):
        """Local damping alpha, viscous c (1/s) and the bonds' stiffness-proportional damping time beta (s)."""
        self.alpha, self.visc, self.beta = float(alpha), float(visc), float(beta)

    # -- the cycle ---------------------------------------------------------------------
    def forces(self, dt: float):
        """Bond forces, then every particle's net force and torque (contacts, walls, applied)."""
        g = self.grid
        g.bin_into(self.x, self.order)
        b = self.bonds
        c, s = b.c, b.s
        if b.n:
            self.new_breaks = self.k.bond_forces(
                self.x,
                self.v,
                self.th,
                self.om,
                b.i,
                b.j,
                b.state,
                c["knA"],
                c["ksA"],
                c["kr"],
                c["area"],
                c["zsec"],
                c["sig_c"],
                c["tau_c"],
                c["d0"],
                c["ai"],
                c["aj"],
                c["phi0"],
                c["th0i"],
                c["th0j"],
                s["fn"],
                s["fs"],
                s["mb"],
                s["sig"],
                s["tau"],
                s["fx"],
                s["fy"],
                s["mi"],
                s["mj"],
                s["tbreak"],
                b.xbreak,
                self.time,
                self.beta,
            )
        self._cj, self.cj = self.cj, self._cj
        self._cs, self.cs = self.cs, self._cs
        self.worst = self.k.particle_forces(
            self.x,
            self.v,
            self.om,
            self.r,
            self.fext,
            self.mext,
            self.order,
            g.cell_start,
            g.lo,
            g.inv_cell,
            g.n[0],
            g.n[1],
            self.bstart,
            self.bidx,
            self.bside,
            b.i,
            b.j,
            b.state,
            b.contact,
            s["fx"],
            s["fy"],
            s["mi"],
            s["mj"],
            c["knA"],
            c["ksA"],
            c["kr"],
            c["ai"],
            c["aj"],
            self.kn,
            self.ks,
            self.mu,
            self._cj,
            self._cs,
            self.cj,
            self.cs,
            self.wp,
            self.wn,
            self.wkn,
            self.wzeta,
            self.wv,
            self.m,
            self.fwall,
            self.F,
            self.M,
            self.kt,
            self.krot,
            self.fmag,
            dt,
        )

    def advance(
        self,
        t_end: float,
        max_steps: int,
        safety: float,
        dt_fixed: float = 0.0,
        dt_max: float = np.inf,
        box=None,
        reach=None,
    ):
        """Whole steps in compiled code (see :func:`kernels.advance`); needs :meth:`forces` called once
        before.  ``reach``: the stable step's floor stiffnesses (default :meth:`reach`).
        Returns (steps, health code, index, new breaks, last dt)."""
        k_reach, ks_reach = self.reach() if reach is None else reach
        g, b = self.grid, self.bonds
        c, s = b.c, b.s
        lo, hi = (np.array([-np.inf, -np.inf]), np.array([np.inf, np.inf])) if box is None else box
        steps, t, code, idx, nbreak, worst, dt = self.k.advance(
            self.x,
            self.v,
            self.th,
            self.om,
            self.r,
            self.m,
            self.inertia,
            self.inv_m,
            self.inv_i,
            self.motion,
            self.vpres,
            self.fext,
            self.mext,
            self.F,
            self.M,
            self.kt,
            self.krot,
            self.fmag,
            self.order,
            g.cell_start,
            g.lo,
            g.inv_cell,
            g.n[0],
            g.n[1],
            b.i,
            b.j,
            b.state,
            c["knA"],
            c["ksA"],
            c["kr"],
            c["area"],
            c["zsec"],
            c["sig_c"],
            c["tau_c"],
            c["d0"],
            c["ai"],
            c["aj"],
            c["phi0"],
            c["th0i"],
            c["th0j"],
            s["fn"],
            s["fs"],
            s["mb"],
            s["sig"],
            s["tau"],
            s["fx"],
            s["fy"],
            s["mi"],
            s["mj"],
            s["tbreak"],
            b.xbreak,
            self.bstart,
            self.bidx,
            self.bside,
            b.contact,
            self.kn,
            self.ks,
            self.mu,
            self.cj,
            self.cs,
            self._cj,
            self._cs,
            self.wp,
            self.wn,
            self.wkn,
            self.wzeta,
            self.wv,
            self.fwall,
            self.alpha,
            self.visc,
            self.time,
            t_end,
            max_steps,
            safety,
            dt_fixed,
            dt_max,
            k_reach,
            ks_reach,
            lo,
            hi,
            self.beta,
        )
        self.time = t
        self.worst = worst
        self.new_breaks = nbreak
        return steps, code, idx, nbreak, dt

    def predict(self, dt: float):
        self.k.kick_drift(
            self.x,
            self.v,
            self.th,
            self.om,
            self.F,
            self.M,
            self.inv_m,
            self.inv_i,
            self.motion,
            self.vpres,
            self.alpha,
            self.visc,
            dt,
        )
        if self.wp.shape[0]:
            self.wp += dt * self.wv

    def correct(self, dt: float):
        self.k.kick(self.v, self.om, self.F, self.M, self.inv_m, self.inv_i, self.motion, self.alpha, self.visc, dt)

    def step(self, dt: float):
        self.predict(dt)
        self.time += dt
        self.forces(dt)
        self.correct(dt)

    # -- measures ----------------------------------------------------------------------
    def stable_dt(self) -> float:
        """sqrt(m / k) over free particles, k the sum of their springs' stiffnesses (s)."""
        return float(
            self.k.stable_step(self.m, self.inertia, self.kt, self.krot, self.motion, self.r, *self.reach(), self.beta)
        )

    def reach(self) -> tuple[float, float]:
        """Stiffnesses (N/m) of the stiffest single contact a disc may enter, the floor of the
        stable step's spring sums: (disc-disc kn + ks or a platen's kn, disc-disc ks)."""
        return max(self.kn + self.ks, float(self.wkn.max(initial=0.0))), float(self.ks)

    def unbalanced(self) -> float:
        return float(self.k.unbalanced_ratio(self.F, self.fmag, self.motion))

    def contact_counts(self) -> np.ndarray:
        """Contacts plus intact bonds of each particle."""
        n_c = (self.cj >= 0).sum(axis=1)
        b = self.bonds
        if b.n:
            intact = b.state == K.INTACT
            nb = np.bincount(b.i[intact], minlength=self.n) + np.bincount(b.j[intact], minlength=self.n)
            # a parallel bond's pair is usually also a contact: count the pair once
            both = np.zeros(self.n, np.int64)
            for p, q in ((b.i, b.j), (b.j, b.i)):
                sel = intact & (b.contact == 1)
                has = (self.cj[p[sel]] == q[sel, None]).any(axis=1)
                np.add.at(both, p[sel][has], 1)
            return n_c + nb - both
        return n_c

    def touching_pairs(self, gap: float) -> np.ndarray:
        """Pairs (i < j) whose surfaces are closer than ``gap`` (m); (k, 2) int64."""
        return touching_pairs(self.x, self.r, gap, self.grid_box())

    def grid_box(self):
        lo = self.grid.lo
        hi = lo + self.grid.length
        return [[lo[0], hi[0]], [lo[1], hi[1]]]


def touching_pairs(x, r, gap: float, box=None) -> np.ndarray:
    """Pairs (i < j) of discs (centres ``x``, radii ``r``) whose surfaces are closer than
    ``gap`` (m); (k, 2) int64.  ``box``: a box holding every centre (default: their bounds)."""
    if x.shape[0] < 2:
        return np.zeros((0, 2), np.int64)
    reach = 2.0 * float(r.max()) + gap
    if box is None:
        lo, hi = x.min(axis=0) - reach, x.max(axis=0) + reach
        box = [[lo[0], hi[0]], [lo[1], hi[1]]]
    pairs = CellGrid(box, reach).pairs(x)
    d = x[pairs[:, 1]] - x[pairs[:, 0]]
    keep = np.hypot(d[:, 0], d[:, 1]) - r[pairs[:, 0]] - r[pairs[:, 1]] < gap
    return pairs[keep]
