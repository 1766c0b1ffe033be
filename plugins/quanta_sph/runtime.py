"""The SPH phase at run time: particle store, compiled loops, stages of the cycle."""

from __future__ import annotations

import math

import numba
import numpy as np

from quanta.compile import Loops
from quanta.errors import SimulationError
from quanta.neighbors import CellGrid, GridTooLarge, balanced_order, neighbour_cell
from quanta.particles import FieldSpec, ParticleStore, SetInfo
from quanta.phase import ParticleView, Phase, SetData
from quanta.plan import Skipped, Stage

from . import integrate as I
from .codegen import generate
from .hosting import CAPABILITY, BoundaryHost
from .leaks import WallGuard
from .walls import CarriedWall

FIELDS = {
    "x": FieldSpec("x", (2,), np.float64, "position (m)"),
    "v": FieldSpec("v", (2,), np.float64, "velocity (m/s); for walls, the wall surface velocity"),
    "a": FieldSpec("a", (2,), np.float64, "acceleration (m/s^2)"),
    "m": FieldSpec("m", (), np.float64, "mass (kg/m: per m of thickness)"),
    "rho": FieldSpec("rho", (), np.float64, "density (kg/m^3)"),
    "drho": FieldSpec("drho", (), np.float64, "density rate (kg/m^3/s)"),
    "p": FieldSpec("p", (), np.float64, "pressure (Pa)"),
    "cs": FieldSpec("cs", (), np.float64, "sound speed (m/s)"),
    "dv_xsph": FieldSpec("dv_xsph", (2,), np.float64, "XSPH velocity correction (m/s)"),
    "e": FieldSpec("e", (), np.float64, "specific internal energy (J/kg)"),
    "h": FieldSpec("h", (), np.float64, "smoothing length (m)"),
    "v_wall": FieldSpec("v_wall", (2,), np.float64, "extrapolated wall velocity for the viscous term (m/s)"),
    "dr_shift": FieldSpec("dr_shift", (2,), np.float64, "particle shift applied at the next drift (m)"),
    "de": FieldSpec("de", (), np.float64, "rate of specific internal energy (W/kg)"),
    "divv": FieldSpec("divv", (), np.float64, "velocity divergence of the last rate evaluation (1/s)"),
    "id": FieldSpec("id", (), np.int64, "global particle id (-)"),
    "set": FieldSpec("set", (), np.int32, "index of the particle set"),
    "mat": FieldSpec("mat", (), np.int32, "material (fluid) index for the EOS and viscosity"),
    "kind": FieldSpec("kind", (), np.int32, "0 fluid, k > 0 wall model k"),
    "wall_normal": FieldSpec("wall_normal", (2,), np.float64, "wall normal into the fluid (-)"),
    "wall_depth": FieldSpec("wall_depth", (), np.float64, "distance behind the wall surface (m)"),
    "f_couple": FieldSpec("f_couple", (2,), np.float64, "coupling force held over the step (N per m of thickness)"),
    "a_wall": FieldSpec("a_wall", (2,), np.float64, "acceleration of carried boundary particles (m/s^2)"),
    "o_wall": FieldSpec(
        "o_wall",
        (2,),
        np.float64,
        "offset of a carried boundary particle from its body's centre of "
        'curvature, for wall_velocity "normal" (m; 0: not used)',
    ),
    "a_carried": FieldSpec(
        "a_carried",
        (2,),
        np.float64,
        "acceleration from carried boundary particles, applied over the next step (m/s^2)",
    ),
    "vol": FieldSpec(
        "vol", (), np.float64, "area of a carried boundary particle (m^2): its volume per metre of thickness"
    ),
    "f_react": FieldSpec("f_react", (2,), np.float64, "force of the fluid on a carried boundary particle (N/m)"),
    "zone": FieldSpec(
        "zone",
        (),
        np.int32,
        "open-boundary zone (-); 0, or 1 + the index of the open boundary whose zone holds the particle",
    ),
}
#: the units of each fluid set's series in /history (:meth:`SPHRuntime.history`), per metre of thickness
FLUID_HISTORY_UNITS = {
    "mass": "kg/m",
    "momentum_x": "kg m/s/m",
    "momentum_y": "kg m/s/m",
    "kinetic_energy": "J/m",
    "count": "-",
}
#: a [[probe]]'s reading's unit, by quantity
PROBE_UNITS = {"p": "Pa", "rho": "kg/m^3", "vx": "m/s", "vy": "m/s"}
#: optional [sph] slots: runtime attribute, slot key, what is left out without it
OPTIONAL_SLOTS = (
    ("viscosity", "viscosity", "viscosity term"),
    ("diffusion", "density_diffusion", "density diffusion"),
    ("xsph", "velocity_correction", "velocity correction (XSPH)"),
    ("shifting", "shifting", "particle shifting"),
    ("energy", "energy", "energy equation and e, de fields"),
    ("heat", "heat", "artificial heat"),
    ("smoothing", "smoothing_length", "smoothing-length evolution and h field"),
)
_EMPTY2 = np.zeros((1, 2))
_EMPTY1 = np.zeros(1)
_EMPTY_INT = np.zeros(1, np.int32)


class SPHRuntime(Phase):
    """The SPH phase: particle store (capacity + active count), generated loops, stages of the cycle."""

    name = "sph"
    #: boundaries: periodic wrap, open boundaries, deletion; neighbours: cell lists; density: summation or rates;
    #: eos: pressure, wall extrapolation; rates: the pair loops
    slots = ("boundaries", "neighbours", "density", "eos", "rates")

    def __init__(self, scene, cfg):
        self.scene = scene
        self.cfg = cfg
        self._init_components(cfg)
        self._init_domain(scene.core)
        self._init_forces_and_time_step(scene, cfg)
        self._init_materials(cfg.fluids)
        kind_of = self._init_wall_kinds(scene, cfg)
        self._init_store(cfg, kind_of)
        self._init_loops(cfg)
        self._init_run_state(cfg)

    # -- set-up (the parts of __init__, in order) --------------------------------------------
    def _init_components(self, cfg):
        """The components of the [sph] slots, their parameter rows, h and the cut."""
        comps = cfg.components
        self.kernel, self.density, self.eos, self.viscosity = (
            comps[s] for s in ("kernel", "density", "eos", "viscosity")
        )
        self.pressure_gradient = comps["pressure_gradient"]
        self.diffusion = comps.get("density_diffusion")
        self.diff_prm = self.diffusion.prm() if self.diffusion is not None else _EMPTY1
        self.xsph = comps.get("velocity_correction")
        self.energy = comps.get("energy")
        self.heat = comps.get("heat")
        self.heat_prm = self.heat.prm() if self.heat is not None else _EMPTY1
        #: the rates loop stores div v for the next evaluation (``divv_a``): heat models and switched viscosities read it
        self.tracks_divv = self.heat is not None or getattr(self.viscosity, "needs_divergence", False)
        self.shifting = comps.get("shifting")
        self.smoothing = comps.get("smoothing_length")
        #: components of slots this plugin does not know (a third party's pair terms and passes)
        self.extra = list(getattr(cfg, "extra", []))
        self.xsph_prm = self.xsph.prm() if self.xsph is not None else _EMPTY1
        dx = cfg.spacing
        self.h = cfg.table.h_over_dx * dx
        self.rc = self.kernel.support * self.h
        self.shift_prm = self.shifting.prm(dx, self.kernel.W(dx, self.h)) if self.shifting is not None else _EMPTY1
        self.shift_in_continuity = self.shifting is not None and bool(
            getattr(self.shifting.params, "in_continuity", False)
        )
        self._transport = None  # v + dr_shift / dt, the continuity equation's velocities (shift_in_continuity)

    def _init_domain(self, core):
        """The box, its periodic axes and the cell grid."""
        box = core.domain.box
        self.per = ("x" in core.domain.periodic, "y" in core.domain.periodic)
        self.lo = np.array([box[0][0], box[1][0]])
        self.hi = np.array([box[0][1], box[1][1]])
        self.length = self.hi - self.lo
        self.grid = CellGrid(box, self.rc, self.per)  # its size checked by the validator (grid_too_large)
        self._corder = None  # the cells' visiting order for this cell list (_cell_order)
        self._orders = {}
        # varying h: the cells are sized by the fluid's mean h (cell_h), the loops reach past them as far as each
        # particle's pairs can (hc: the largest h per cell and of all); rc stays the largest support reached
        self.cell_h = self.h
        self._hc = np.zeros(self.grid.ncell + 1)
        self._gp = self.grid.params()

    def _init_forces_and_time_step(self, scene, cfg):
        """The body force, the periodic wrap, the time-step bounds and factors, the health limits."""
        core = scene.core
        bf = scene.slots.get("body_force")
        self.body_force = None if bf is None or (hasattr(bf, "is_zero") and bf.is_zero()) else bf
        self.bf_prm = self.body_force.prm() if self.body_force is not None else _EMPTY1
        self.periodic = (
            scene.registry.get("boundary", "periodic")(
                scene.registry.get("boundary", "periodic").Params(axes=list(core.domain.periodic))
            )
            if any(self.per)
            else None
        )
        self.ts = core.time_step  # generic bounds: fixed, max
        self.factors = cfg.table.time_step  # this phase's safety factors: cfl, viscous, force
        self.limits_cfg = cfg.table.limits
        vf = self.limits_cfg.vacuum_fill
        #: a gas may not tear (check_vacuum): the kernel fill below which a vacuum has opened (0: not checked)
        self.vacuum_fill = (self.VACUUM_FILL if self.eos.needs_energy else 0.0) if vf is None else vf

    def _init_materials(self, fluids):
        """Materials: one per fluid."""
        self.eos_prm = np.array([self.eos.material_params(f.rho0) for f in fluids])
        self.rho0 = np.array([f.rho0 for f in fluids])
        self.c0 = np.array([self.eos.c0(f.rho0) for f in fluids])
        self.nu = np.array([f.nu for f in fluids])
        self.mu_mat = self.rho0 * self.nu
        self.visc_prm = self.viscosity.prm() if self.viscosity is not None else _EMPTY1

    def _init_wall_kinds(self, scene, cfg) -> dict:
        """Wall models -> kind codes, and what each kind takes part in; returns the kind of each wall model's type."""
        self.wall_models = []
        kind_of = {}
        for ws in cfg.walls:
            key = type(ws.model)
            if key not in kind_of:
                self.wall_models.append(ws.model)
                kind_of[key] = len(self.wall_models)
        # boundary particles carried by another phase's bodies: a kind of their own, made when a coupling
        # law that places them names one of these fluids (their particles come at the law's set-up)
        fluid_names = {f.name for f in cfg.fluids}
        self.carried_kind = 0
        if any(
            CAPABILITY in getattr(c.law, "needs", ()) and c.between[0] in fluid_names
            for c in getattr(scene, "couplings", [])
        ):
            self.wall_models.append(CarriedWall(CarriedWall.Params()))
            self.carried_kind = len(self.wall_models)
        # per kind: takes part in the density sums / evolves its density / is extrapolated from the fluid
        nk = len(self.wall_models) + 1
        self.in_sums = np.zeros(nk, np.int32)
        self.evolves = np.zeros(nk, np.int32)
        self.extrap = np.zeros(nk, np.int32)
        self.in_sums[0] = self.evolves[0] = 1
        for k, model in enumerate(self.wall_models, start=1):
            self.in_sums[k] = 1 if model.in_pressure else 0
            self.extrap[k] = 1 if model.extrapolates else 0
            self.evolves[k] = 1 if model.in_pressure and not model.extrapolates else 0
        self.extrapolating = bool(self.extrap.any())
        self.needs_geometry = any(m.needs_geometry for m in self.wall_models)
        self.summation = self.density.kind == "sum"
        self.shepard_every = int(getattr(self.density.params, "shepard_every", 0) or 0)
        self._filter_count = 0
        return kind_of

    def _init_store(self, cfg, kind_of):
        """The particle store: its fields, the fluid and wall sets, their parameter rows, the permuted fields."""
        n_f = [len(x) for x in cfg.fluid_x]
        n_w = [len(ws.x) for ws in cfg.walls]
        n = sum(n_f) + sum(n_w)
        st = self.store = ParticleStore(n)
        self._add_fields(cfg)
        self.set_prm_rows = []
        i0, set_index = self._fill_fluid_sets(cfg)
        self._fill_wall_sets(cfg, kind_of, i0, set_index)
        st.assign_ids()
        width = max(len(r) for r in self.set_prm_rows)
        self.set_prm = np.zeros((len(self.set_prm_rows), width))
        for i, r in enumerate(self.set_prm_rows):
            self.set_prm[i, : len(r)] = r
        self.permuted = [
            k
            for k in st.arrays
            if k
            not in (
                "a",
                "drho",
                "p",
                "cs",
                "dv_xsph",
                "de",
                "dr_shift",
                "v_wall",
                "a_carried",
                "f_react",
                *self.own_fields,
            )
        ]

    def _add_fields(self, cfg):
        """The store's fields: the core ones, those the components and walls need, the extra components' own."""
        st = self.store
        for name in ("x", "v", "a", "m", "rho", "drho", "p", "id", "set", "mat", "kind"):
            st.add_field(FIELDS[name])
        self.needs_sound_speed = any(
            getattr(c, "needs_sound_speed", False) for c in (self.viscosity, self.heat, *self.extra)
        )
        if self.needs_sound_speed:
            st.add_field(FIELDS["cs"])
        if self.xsph is not None:
            st.add_field(FIELDS["dv_xsph"])
        if self.energy is not None:
            st.add_field(FIELDS["e"])
            st.add_field(FIELDS["de"])
        if self.shifting is not None:
            st.add_field(FIELDS["dr_shift"])
        if self.extrapolating:
            st.add_field(FIELDS["v_wall"])
        if self.smoothing is not None:
            st.add_field(FIELDS["h"], value=self.h)
        if self.tracks_divv:
            st.add_field(FIELDS["divv"])
        if self.needs_geometry:
            st.add_field(FIELDS["wall_normal"])
            st.add_field(FIELDS["wall_depth"])
        if self.carried_kind:
            for name in ("a_wall", "o_wall", "a_carried", "f_react", "vol"):
                st.add_field(FIELDS[name])
        if cfg.zones:
            st.add_field(FIELDS["zone"])
        self.own_fields = []  # the fields the extra components' gather passes fill (scratch: not permuted)
        for c in self.extra:
            for gp in c.passes():
                for f, desc in gp.fields:
                    st.add_field(FieldSpec(f, (), np.float64, f"{desc} ({c.role}: {c.name})"))
                    self.own_fields.append(f)

    def _fill_fluid_sets(self, cfg) -> tuple[int, int]:
        """The fluids' particles and sets, first in the store; returns (next row, next set index)."""
        st = self.store
        i0 = 0
        set_index = 0
        for fi, (f, xs) in enumerate(zip(cfg.fluids, cfg.fluid_x)):
            sl = slice(i0, i0 + len(xs))
            st["x"][sl] = xs
            st["v"][sl] = cfg.fluid_v[fi]
            st["m"][sl] = cfg.fluid_rho[fi] * f.fill.spacing**2  # the lattice's own density
            st["rho"][sl] = cfg.fluid_rho[fi]
            if self.energy is not None:
                st["e"][sl] = cfg.fluid_e[fi]
            st["mat"][sl] = fi
            st["kind"][sl] = 0
            st["set"][sl] = set_index
            if cfg.zones:
                st["zone"][sl] = cfg.fluid_zone[fi]
            st.sets.append(
                SetInfo(
                    f.name,
                    set_index,
                    "fluid",
                    ("x", "v", "rho", "p", "m", "id")
                    + (("e",) if self.energy is not None else ())
                    + (("zone",) if cfg.zones else ())
                    + (("h",) if self.smoothing is not None else ()),
                )
            )
            self.set_prm_rows.append(np.zeros(1))
            set_index += 1
            i0 += len(xs)
        return i0, set_index

    def _fill_wall_sets(self, cfg, kind_of, i0, set_index):
        """The walls' particles and sets, after the fluids' (from row ``i0``, set ``set_index``)."""
        st = self.store
        fluids = cfg.fluids
        dx = cfg.spacing
        for ws in cfg.walls:
            sl = slice(i0, i0 + len(ws.x))
            fl = fluids[ws.fluid_index]
            sp = ws.config.spacing or dx
            st["x"][sl] = ws.x
            st["v"][sl] = ws.config.velocity
            st["m"][sl] = fl.rho0 * sp**2
            st["rho"][sl] = fl.rho0
            st["mat"][sl] = ws.fluid_index
            st["kind"][sl] = kind_of[type(ws.model)]
            st["set"][sl] = set_index
            if self.energy is not None:
                st["e"][sl] = self.eos.reference_energy(fl.rho0)
            if self.needs_geometry:
                st["wall_normal"][sl] = ws.normal
                st["wall_depth"][sl] = ws.depth
            fields = ("x", "v", "m", "id") + (("rho", "p") if ws.model.in_pressure else ())
            st.sets.append(SetInfo(ws.config.name, set_index, "wall", fields, {"model": ws.model.name}))
            self.set_prm_rows.append(
                ws.model.set_params({"spacing": sp, "c0": self.c0[ws.fluid_index], "rho0": fl.rho0, "h": self.h})
            )
            set_index += 1
            i0 += len(ws.x)

    def _init_loops(self, cfg):
        """The generated loops for these components: their source, compiled (and the extra components' rows)."""
        source, deps, self.pass_args = generate(
            self.kernel,
            self.density,
            self.eos,
            self.viscosity,
            self.wall_models,
            self.body_force,
            self.xsph,
            self.energy,
            self.heat,
            self.shifting,
            variable_h=self.smoothing is not None,
            pressure_gradient=self.pressure_gradient,
            diffusion=self.diffusion,
            zones=bool(cfg.zones),
            materials=len(cfg.fluids),
            extra=self.extra,
            isotropy=self.vacuum_fill > 0,
        )
        self._rows = {type(c): np.asarray(c.prm(), np.float64) for c in self.extra}
        self.source = source
        self.loops = Loops.generated(source, depends_on=deps + [I, neighbour_cell], prefix="quanta_sph")

    def _init_run_state(self, cfg):
        """Timings, counters and versions of the run, and the open-boundary zones."""
        st = self.store
        self.timings = {"neighbours": 0.0, "rates": 0.0, "other": 0.0}
        self.leaving = cfg.table.leaving
        self.deleted = np.zeros(len(st.sets), np.int64)  # particles deleted per set (leaving = "delete")
        self._version = 0  # changes whenever rows move (reorder, add, remove): views re-find their rows
        self._row_of = None
        self._row_version = -1
        self._wall_mass_set = False
        self._step = 0
        self._time = 0.0
        self.zones = None
        if cfg.zones:
            from .zones import Zones

            self.zones = Zones(self, cfg.zones)
        self.guard = WallGuard(cfg.walls, cfg.spacing, cfg.table.limits.wall_leaks)

    # -- the stages -------------------------------------------------------------------
    def _predict(self, dt):
        st = self.store
        I.kick(st["v"], st["a"], st["kind"], dt)
        if "f_couple" in st:  # the coupling force's whole impulse over the step, before the drift (as a disc gets it)
            I.kick_force(st["v"], st["f_couple"], st["m"], st["kind"], 2.0 * dt)
        if self.energy is not None:
            I.kick_energy(st["e"], st["de"], st["kind"], dt)
        if self.xsph is not None:
            I.drift_corrected(st["x"], st["v"], st["dv_xsph"], st["kind"], dt)
        else:
            I.drift(st["x"], st["v"], st["kind"], dt)
        if self.shifting is not None:
            I.shift(st["x"], st["dr_shift"], st["kind"])

    def _wrap(self, dt):
        self.periodic.apply(self.store["x"], self.lo, self.length)

    def _neighbours(self, dt=0.0):
        st = self.store
        if st.pending_removal:  # compaction with the cell rebuild: bin the particles that stay
            st.compact()
        order = self.grid.bin(st["x"])
        st.permute(order, self.permuted)
        self._version += 1
        if self.smoothing is not None:
            self.grid.cell_max(st["h"], self._hc)
        self._corder = None  # chosen for this cell list when a loop first asks

    def _cell_order(self) -> np.ndarray:
        """The order the loops visit the cells in: theirs when numba's equal pieces of it (one per thread) hold
        about equal numbers of particles (a box the fluid fills), else :func:`quanta.neighbors.balanced_order`
        (a water column in a tank; that order costs a full box 0.1-0.3 % of locality)."""
        g = self.grid
        t = numba.get_num_threads()
        key = ("plain", g.ncell)
        if t > 1:
            load = np.diff(g.cell_start[(np.arange(t + 1) * g.ncell) // t])
            if load.max() > 1.1 * max(1, int(g.cell_start[-1])) / t:
                key = ("balanced", g.ncell)
        order = self._orders.get(key)
        if order is None:
            order = self._orders[key] = (
                balanced_order(g.ncell, numba.config.NUMBA_NUM_THREADS)
                if key[0] == "balanced"
                else np.arange(g.ncell, dtype=np.int64)
            )
        return order

    def _grid_args(self):
        """The arguments every pair loop starts with: the cell list and its order, the periodic lengths, the cut
        and h."""
        g = self.grid
        if self._corder is None:
            self._corder = self._cell_order()
        return (
            g.cell_start,
            self._corder,
            g.n[0],
            g.n[1],
            self.per[0],
            self.per[1],
            self.length[0],
            self.length[1],
            self.rc * self.rc,
            self.h,
            self._hh(),
            self._hc,
            self._gp,
        )

    def _use_grid(self, cell_h: float) -> None:
        """Cells of the support of ``cell_h`` (at least that of the largest h reached with one h)."""
        radius = self.kernel.support * cell_h if self.smoothing is not None else self.rc
        self.grid = CellGrid(self.scene.core.domain.box, radius, self.per)
        self._corder = None  # (of the cells of the grid before)
        self.cell_h = cell_h
        self._hc = np.zeros(self.grid.ncell + 1)
        self._gp = self.grid.params()

    def _leaving(self, dt=0.0):
        """Fluid particles past a non-periodic side of the box: marked for deletion (gone at the cell rebuild)."""
        st = self.store
        out = I.outside(st["x"], st["kind"], self.lo, self.hi, self.per[0], self.per[1]) & ~st.removed_mask()
        if out.any():
            self.deleted += np.bincount(st["set"][out], minlength=len(st.sets))
            st.remove(out)

    def _zone_exchange(self, dt):
        self.zones.exchange(dt)

    def _zone_state(self, dt=0.0):
        self.zones.apply_state()
        if self.smoothing is not None:  # h of the zone particles from the density they were given
            self._smoothing()

    def _zone_hold(self, dt=0.0):
        self.zones.hold()

    def density_of(self, p: np.ndarray, e: np.ndarray, fluid: int) -> np.ndarray:
        """The density fluid ``fluid`` (its index) has at pressures ``p`` and energies ``e``: its EOS, compiled."""
        out = np.empty(p.shape[0])
        self.mod.density_of(
            np.ascontiguousarray(p, np.float64), np.ascontiguousarray(e, np.float64), self.eos_prm[fluid], out
        )
        return out

    def zone_gather(self, rows, xg) -> np.ndarray:
        """(k, 5): sum V W, rho, vx, vy, e of the fluid outside the zones at points xg (zone particles' mirrors)."""
        st = self.store
        g = self.grid
        out = np.zeros((rows.shape[0], 5))
        self.mod.zone_gather(
            *self._grid_args(),
            g.lo,
            g.inv_cell,
            st["x"],
            st["v"],
            st["rho"],
            st["e"] if self.energy is not None else _EMPTY1,
            st["m"],
            st["kind"],
            st["mat"],
            st["zone"],
            rows.astype(np.int64),
            np.ascontiguousarray(xg),
            out,
        )
        return out

    def _density_sum(self, dt=0.0, shepard=False):
        st = self.store
        out = st.spare("rho")
        f = self.mod.density_shepard if shepard else self.mod.density_sum
        f(*self._grid_args(), st["x"], st["rho"], st["m"], st["kind"], self.in_sums, out)
        st.swap("rho")

    def _density_rate(self, dt=0.0):
        """d(rho)/dt from the positions just drifted and the half-step velocities, then rho += dt drho. With a
        shift in the continuity equation (``[sph].shifting`` ``in_continuity``) the velocities are those the
        particles moved with, v + dr_shift / dt: the shift just applied changes the density as the drift does."""
        st = self.store
        v = st["v"]
        if dt and self.shift_in_continuity:
            if self._transport is None or self._transport.shape != v.shape:
                self._transport = np.empty_like(v)
            I.transport_velocity(v, st["dr_shift"], st["kind"], dt, self._transport)
            v = self._transport
        self.mod.density_rates(
            *self._grid_args(),
            st["x"],
            v,
            st["rho"],
            st["p"],
            st["e"] if self.energy is not None else _EMPTY1,
            st["m"],
            st["kind"],
            st["mat"],
            self.eos_prm,
            self.in_sums,
            self.evolves,
            self.bf_prm,
            self.diff_prm,
            st["drho"],
        )
        if dt:
            I.drift_density(st["rho"], st["drho"], st["kind"], self.evolves, dt)

    def _shepard_filter(self, dt=0.0):
        self._filter_count += 1
        if self._filter_count % self.shepard_every == 0:
            self._density_sum(dt, shepard=True)

    def _pressure(self, dt=0.0):
        st = self.store
        self.mod.pressure(
            st["rho"],
            st["e"] if self.energy is not None else _EMPTY1,
            st["mat"],
            self.eos_prm,
            st["p"],
            st["cs"] if self.needs_sound_speed else _EMPTY1,
        )

    def _hh(self):
        return self.store["h"] if self.smoothing is not None else _EMPTY1

    def _smoothing(self, dt=0.0):
        """h_a from the density.  The largest support reached (rc, never shrinking) is checked against the
        periodic lengths; the cells follow the fluid's mean h: rebuilt (with a new cell sort) when it leaves
        [0.8, 1.25] of the h they were sized by, so that a particle visits about the cells its own support
        reaches however far the largest h has grown (docs/performance.md)."""
        st = self.store
        hmax, hmean = self.smoothing.update(st["h"], st["m"], st["rho"], st["kind"], self.h, self.cfg.table.h_over_dx)
        if self.kernel.support * hmax > self.rc:
            rc = self.kernel.support * hmax * 1.1
            for axis in range(2):
                if self.per[axis] and self.length[axis] < 2.0 * rc:
                    raise SimulationError(
                        f"the smoothing length grew to h = {hmax:.4g} m: its support {rc:.4g} m needs a periodic length "
                        f"of at least {2 * rc:.4g} m along {'xy'[axis]} (it is {self.length[axis]:.4g} m); widen "
                        "[domain].box along that axis or lower [sph].smoothing_length.max_growth"
                    )
            self.rc = rc
        if hmean > 0.0 and not 0.8 <= hmean / self.cell_h <= 1.25:
            try:
                self._use_grid(hmean)
            except GridTooLarge:  # (h fell so far that cells of its support would not fit: keep the cells)
                pass
            else:
                self._neighbours()
                return
        self.grid.cell_max(st["h"], self._hc)

    def _wall_extrapolate(self, dt=0.0):
        st = self.store
        self.mod.wall_extrapolate(
            *self._grid_args(),
            st["x"],
            st["v"],
            st["rho"],
            st["p"],
            st["e"] if self.energy is not None else _EMPTY1,
            st["kind"],
            st["mat"],
            st["set"],
            self.set_prm,
            self.extrap,
            self.eos_prm,
            self.bf_prm,
            st["v_wall"],
            st["a_wall"] if self.carried_kind else _EMPTY2,
            st["a"],
            st["a_carried"] if self.carried_kind else st["a"],
        )
        if self.carried_kind:  # a carried boundary particle keeps its area: its mass follows its density
            c = st["kind"] == self.carried_kind
            st["m"][c] = st["rho"][c] * st["vol"][c]

    def _extra_args(self, name: str) -> list:
        """The arrays a generated pass takes after its fixed arguments (``self.pass_args``): its components' parameter
        rows and the fields gather passes declared."""
        st = self.store
        return [self._rows[key] if kind == "prm" else st[key] for kind, key in self.pass_args.get(name, ())]

    def _gather(self, name: str):
        def run(dt=0.0):
            st = self.store
            getattr(self.mod, name)(
                *self._grid_args(),
                st["x"],
                st["v"],
                st["rho"],
                st["p"],
                st["m"],
                st["kind"],
                st["mat"],
                st["e"] if self.energy is not None else _EMPTY1,
                *self._extra_args(name),
            )

        return run

    def _rates(self, dt=0.0):
        st = self.store
        divv_out = _EMPTY1
        if self.tracks_divv:  # the divergence of this evaluation, read at the next one (walls: 0)
            divv_out = st.spare("divv")
            if self.wall_models:
                divv_out[st["kind"] != 0] = 0.0
        wn = st["wall_normal"] if self.needs_geometry else _EMPTY2
        wd = st["wall_depth"] if self.needs_geometry else _EMPTY1
        self.mod.rates(
            *self._grid_args(),
            st["x"],
            st["v"],
            st["rho"],
            st["p"],
            st["cs"] if self.needs_sound_speed else _EMPTY1,
            st["m"],
            st["kind"],
            st["mat"],
            self.eos_prm,
            st["set"],
            wn,
            wd,
            self.mu_mat,
            self.visc_prm,
            self.set_prm,
            self.bf_prm,
            self.xsph_prm,
            st["e"] if self.energy is not None else _EMPTY1,
            st["divv"] if self.tracks_divv else _EMPTY1,
            self.heat_prm,
            self.shift_prm,
            st["v_wall"] if self.extrapolating else _EMPTY2,
            st["o_wall"] if self.carried_kind else _EMPTY2,
            st["a"],
            st["dv_xsph"] if self.xsph is not None else _EMPTY2,
            st["de"] if self.energy is not None else _EMPTY1,
            divv_out,
            st["dr_shift"] if self.shifting is not None else _EMPTY2,
            st["a_carried"] if self.carried_kind else _EMPTY2,
            *self._extra_args("rates"),
        )
        if self.carried_kind:  # the same pair terms with the same inputs (the divergence read before the swap)
            self.mod.carried_reaction(
                *self._grid_args(),
                st["x"],
                st["v"],
                st["rho"],
                st["p"],
                st["cs"] if self.needs_sound_speed else _EMPTY1,
                st["m"],
                st["kind"],
                st["mat"],
                self.eos_prm,
                self.mu_mat,
                self.visc_prm,
                st["e"] if self.energy is not None else _EMPTY1,
                st["divv"] if self.tracks_divv else _EMPTY1,
                st["v_wall"],
                st["o_wall"],
                self.carried_kind,
                st["f_react"],
                *self._extra_args("rates"),
            )
        if self.tracks_divv:
            st.swap("divv")

    def _correct(self, dt):
        st = self.store
        I.kick(st["v"], st["a"], st["kind"], dt)
        if self.energy is not None:
            I.kick_energy(st["e"], st["de"], st["kind"], dt)

    def step(self, dt):
        """One whole step (what the plan's stages do in order); used by benchmarks."""
        for stage in self.stages():
            if stage.run is not None:
                stage.run(dt)

    def stages(self) -> list[Stage]:
        names = self.component_names()
        rho_kick = ", e += dt/2 de" if self.energy is not None else ""
        drift = ("x += dt (v + dv_xsph)" if self.xsph is not None else "x += dt v") + (
            " + dr_shift" if self.shifting is not None else ""
        )
        out = [
            Stage(
                "sph",
                "predict",
                "kick_drift",
                ["integrator: leapfrog"]
                + ([f"velocity_correction: {self.xsph.name}"] if self.xsph is not None else []),
                f"v += dt/2 a{rho_kick}, {drift}",
                self._predict,
            )
        ]
        out += self._boundary_stages()
        out.append(
            Stage(
                "sph",
                "neighbours",
                "cell_list",
                [],
                f"counting-sort cell list, {self.grid.n[0]} x {self.grid.n[1]} cells of >= {self.grid.radius:.4g} m"
                + (
                    " (the support of the fluid's mean h, rebuilt when it changes by 20 %; each particle visits "
                    "the cells its pairs can reach)"
                    if self.smoothing is not None
                    else ""
                )
                + "; arrays reordered by cell (removed particles compacted out)",
                self._neighbours,
            )
        )
        out += self._density_stages(names)
        out += self._eos_stages(names)
        out += self._rate_stages(names)
        if "f_couple" in self.store:
            out[0].detail += " (+ dt f_couple / m first: the coupling force's impulse over the whole step)"
        out.append(Stage("sph", "correct", "kick", ["integrator: leapfrog"], f"v += dt/2 a{rho_kick}", self._correct))
        leave = "particles leaving the domain" if self.leaving == "stop" else "(leaving particles are deleted)"
        out.append(
            Stage(
                "sph",
                "check",
                "blow_up_check",
                [],
                f"NaN/inf, density ratio, Mach number, {leave} (run by the loop after each step)",
            )
        )
        return out

    def _boundary_stages(self) -> list[Stage]:
        """The stages of the boundaries slot: periodic wrap, open boundaries, deletion of leaving particles."""
        out = []
        if self.periodic is not None:
            axes = ", ".join(self.periodic.params.axes)
            out.append(
                Stage(
                    "sph",
                    "boundaries",
                    "periodic_wrap",
                    ["boundary: periodic"],
                    f"wrap positions along {axes}",
                    self._wrap,
                )
            )
        if self.zones is not None:
            out.append(
                Stage(
                    "sph",
                    "boundaries",
                    "open_boundaries",
                    self._zone_components(),
                    "past a zone's outer edge: deleted; across its interface: fluid (out) or zone particle "
                    "(in); inflow lanes seeded every spacing moved, outflow lanes refilled on backflow",
                    self._zone_exchange,
                )
            )
        if self.leaving == "delete" and not all(self.per):
            out.append(
                Stage(
                    "sph",
                    "boundaries",
                    "delete_leaving",
                    [],
                    "fluid particles past a non-periodic side of the box are deleted (counted per fluid)",
                    self._leaving,
                )
            )
        return out

    def _density_stages(self, names) -> list[Stage]:
        """The stages of the density slot: summation or rate, smoothing length or Shepard filter, zone state."""
        out = []
        if self.summation:
            out.append(
                Stage(
                    "sph",
                    "density",
                    "density_sum",
                    [names["density"]],
                    "summation rho = sum m_b W_ab over fluid and in-pressure wall particles",
                    self._density_sum,
                )
            )
        else:
            out.append(
                Stage(
                    "sph",
                    "density",
                    "density_rate",
                    [names["density"]]
                    + ([f"density_diffusion: {self.diffusion.name}"] if self.diffusion is not None else [])
                    + [f"wall: {m.name}" for m in self.wall_models if m.in_pressure],
                    "d(rho)/dt from the drifted positions and half-step velocities; rho += dt drho",
                    self._density_rate,
                )
            )
        if self.smoothing is not None:
            out.append(
                Stage(
                    "sph",
                    "density",
                    "smoothing_length",
                    [f"smoothing_length: {self.smoothing.name}"],
                    "h_a = h_over_dx sqrt(m_a / rho_a); pairs use (h_a + h_b) / 2",
                    self._smoothing,
                )
            )
        elif self.shepard_every:
            out.append(
                Stage(
                    "sph",
                    "density",
                    "shepard_filter",
                    [names["density"]],
                    f"every {self.shepard_every} steps: rho = sum m_b W_ab / sum (m_b/rho_b) W_ab",
                    self._shepard_filter,
                )
            )
        if self.zones is not None:
            out.append(
                Stage(
                    "sph",
                    "density",
                    "zone_state",
                    self._zone_components(),
                    "zone particles: prescribed fields set, the others from the fluid at the point mirrored "
                    "across the interface (Shepard sum)"
                    + ("; their h from that density" if self.smoothing is not None else ""),
                    self._zone_state,
                )
            )
        return out

    def _eos_stages(self, names) -> list[Stage]:
        """The stages of the eos slot: pressure, wall extrapolation."""
        out = [Stage("sph", "eos", "pressure", [names["eos"]], "p = p(rho) for every particle", self._pressure)]
        if self.extrapolating:
            models = ", ".join(f"wall: {m.name}" for m in self.wall_models if m.extrapolates)
            out.append(
                Stage(
                    "sph",
                    "eos",
                    "wall_extrapolation",
                    [models],
                    "wall p, rho and no-slip velocity from the fluid neighbours (Adami 2012)",
                    self._wall_extrapolate,
                )
            )
        return out

    def _rate_stages(self, names) -> list[Stage]:
        """The stages of the rates slot: the extra components' gather passes, the pair loop, the zones' hold."""
        out = []
        walls = [f"wall: {m.name}" for m in self.wall_models]
        for c in self.extra:
            for gp in c.passes():
                out.append(
                    Stage(
                        "sph",
                        "rates",
                        f"pass_{gp.name}",
                        [f"{c.role}: {c.name}"],
                        f"gather over fluid neighbours into {', '.join(f for f, _ in gp.fields)}",
                        self._gather(f"pass_{gp.name}"),
                    )
                )
        terms = [names["pressure_gradient"]]
        terms += ([names["viscosity"]] if self.viscosity else []) + walls
        terms += [f"{c.role}: {c.name}" for c in self.extra if c.pair_terms()]
        if self.energy is not None:
            terms.append(f"energy: {self.energy.name}")
        if self.heat is not None:
            terms.append(f"heat: {self.heat.name}")
        if self.shifting is not None:
            terms.append(f"shifting: {self.shifting.name}")
        if self.body_force is not None:
            terms.append(f"body_force: {self.body_force.name}")
        out.append(
            Stage(
                "sph",
                "rates",
                "pair_loop",
                [names["kernel"]] + terms,
                "one fused gather loop: acceleration of each fluid particle",
                self._rates,
            )
        )
        if self.zones is not None:
            out.append(
                Stage(
                    "sph",
                    "rates",
                    "zone_hold",
                    self._zone_components(),
                    "zone particles keep the velocity they were given: a (and de, XSPH, shift) = 0",
                    self._zone_hold,
                )
            )
        return out

    def _zone_components(self):
        return [f"open_boundary: {z.model.name} ({z.name})" for z in self.zones.zones]

    def skipped(self) -> list[Skipped]:
        out = []
        if self.zones is None:
            out.append(Skipped("sph", "open boundaries", "no [[open_boundary]] zones"))
        if not any(self.per):
            out.append(Skipped("sph", "periodic_wrap", "no periodic axis in [domain].periodic"))
        for attr, slot, what in OPTIONAL_SLOTS:
            if getattr(self, attr) is None:
                out.append(Skipped("sph", what, f"no [sph].{slot} named"))
        if self.body_force is None:
            out.append(Skipped("sph", "body force", "no [body_force], or its acceleration is zero"))
        if not self.wall_models:
            out.append(Skipped("sph", "wall terms", "no [[wall]] sets"))
        if not self.needs_geometry:
            out.append(Skipped("sph", "wall_normal, wall_depth fields", "no wall model needs wall geometry"))
        if not self.summation and not self.shepard_every:
            out.append(
                Skipped(
                    "sph",
                    "density summation pass",
                    f"density scheme {self.density.name!r} is a rate, in its own "
                    "density_rate pass (no Shepard filter: shepard_every = 0)",
                )
            )
        else:
            out.append(
                Skipped(
                    "sph",
                    "density rate",
                    f"density scheme {self.density.name!r} sums the density; no rate is integrated",
                )
            )
        return out

    #: kernels measured unstable below an h / dx (docs/stability.md, quanta bench sph-lattice-stability: a lattice
    #: under pressure rearranges at h = 1.3 and 1.6 dx, stays at rest at 2 dx)
    LATTICE_H_MIN = {"wendland_c2": 2.0}

    def benchmark_box(self, particles):
        from .bench import same_components_box

        return same_components_box(self, particles)

    def perturb_positions(self, scale, rng):
        st = self.store
        fluid = np.nonzero(st["kind"] == 0)[0]
        h = st["h"][fluid] if self.smoothing is not None else np.full(fluid.size, self.h)
        st["x"][fluid] += rng.uniform(-1.0, 1.0, (fluid.size, 2)) * (scale * h)[:, None]
        return int(fluid.size)

    def _zone_gaps(self) -> list[str]:
        """A warning for each open boundary whose fluid leaves more than a spacing empty inside its interface: the
        zone's particles then enter empty space (a fill short of the zones, often a typo)."""
        if self.zones is None:
            return []
        st = self.store
        out = []
        for z in self.zones.zones:
            x = st["x"][(st["kind"] == 0) & (st["zone"] == 0) & (st["mat"] == z.fluid_index)]
            t = x[:, z.tangent_axis]
            x = x[(t >= z.span[0]) & (t <= z.span[1])]
            gap = float((z.depth(x) - z.length).min()) - 0.5 * z.spacing if len(x) else math.inf  # the empty strip
            if gap > z.spacing:
                face = z.edge + z.sign * z.length
                name = self.cfg.fluids[z.fluid_index].name
                out.append(
                    f"warning: open boundary {z.name!r}: fluid {name!r} starts {gap:.4g} m inside its interface "
                    f"({'xy'[z.axis]} = {face:.6g} m): the zone's particles enter empty space there, a free "
                    f"surface; if the fluid was meant to reach the zone, fill it from {'xy'[z.axis]} = {face:.6g} m"
                )
        return out

    def notes(self) -> list[str]:
        """The schemes filled in by default, and warnings on component combinations measured to fail
        (docs/recipes.md)."""
        from .recipes import describe

        out = [describe(self.cfg.flow_class, self.cfg.chosen)] if self.cfg.chosen else []
        t = self.cfg.table
        kernel = self.kernel.name
        h_min = self.LATTICE_H_MIN.get(kernel)
        if h_min is not None and t.h_over_dx < h_min * (1 - 1e-9):
            out.append(
                f"warning: [sph].kernel {kernel} with h_over_dx = {t.h_over_dx:g}: a particle lattice under "
                f"pressure is unstable with this kernel below h = {h_min:g} dx (measured by quanta bench "
                f"sph-lattice-stability; docs/stability.md); use h_over_dx = {h_min:g}"
            )
        g = np.array(getattr(getattr(self.body_force, "params", None), "acceleration", (0.0, 0.0)), float)
        if self.body_force is not None and np.hypot(*g) > 0:
            for ws in self.cfg.walls:  # an evolving wall pressure holding up a fluid's weight
                m = ws.model
                if (
                    m.in_pressure
                    and not m.extrapolates
                    and len(ws.normal)
                    and np.abs(ws.normal @ g).max() > 0.1 * np.hypot(*g)
                ):
                    out.append(
                        f"warning: wall {ws.config.name!r} ({m.name}) holds the fluid's weight with an evolving "
                        "wall density: measured 8.0 % L1 pressure error in a column at rest against 0.78 % with "
                        '{name = "adami"} (extrapolated pressure; examples/flow_classes, docs/recipes.md)'
                    )
        out += self._zone_gaps()
        if self.shifting is not None and not self.eos.needs_energy and self._free_surface():
            out.append(
                "warning: particle shifting with a free surface: it has no free-surface treatment here and "
                "pushes the surface particles outward (measured: a column at rest, examples/flow_classes/"
                "hydrostatic.toml with shifting 0.25, threw a particle out of the box at t = 0.095 s); "
                "drop [sph].shifting"
            )
        if len(self.cfg.fluids) > 1 and self.pressure_gradient.name == "symmetric":
            out.append(
                "warning: several fluids with the symmetric pressure gradient: measured to break a two-layer "
                "column at rest (L1 pressure error 19 %, speeds of 0.6 sqrt(g H); examples/flow_classes, "
                'docs/recipes.md); use pressure_gradient = {name = "colagrossi_landrini"}'
            )
        if len(self.cfg.fluids) > 1 and self.diffusion is None and not self.summation:
            out.append(
                "warning: several fluids without density diffusion: measured 97 % L1 pressure error in a "
                'two-layer column at rest (examples/flow_classes); add density_diffusion = {name = "delta_sph", '
                "delta = 0.1}"
            )
        # a liquid (weakly compressible EOS) periodic on every side, without walls or zones: a shear flow there
        if not (all(self.per) and not self.wall_models and self.zones is None and self.eos.name in ("tait", "linear")):
            return out
        # the pressure at rest (rho = rho0) of a liquid's EOS is its background pressure (a gas's is physical)
        if any(float(self.eos.pressure(float(r[0]), 0.0, r)) > 0.0 for r in self.eos_prm):
            out.append(
                "warning: a background pressure in a flow with no wall and no free surface (periodic on every "
                "side): measured to destroy a shear flow there (Taylor-Green, examples/taylor_green: "
                "docs/recipes.md); set background_pressure = 0"
            )
        if self.summation and self.shifting is None:
            out.append(
                "warning: summation density without particle shifting in a flow with no wall and no free "
                "surface: measured to break up a shear flow (Taylor-Green, docs/recipes.md); use continuity "
                "with delta_sph and shifting"
            )
        return out

    def _free_surface(self) -> bool:
        """Whether the initial particles leave a kernel away from the walls not filled with fluid (recipes.py)."""
        from .recipes import free_surface

        c = self.cfg
        if c.flow_class in ("free surface", "confined"):  # the defaults' choice was made by this very test
            return c.flow_class == "free surface"
        return free_surface(
            c.fluid_x,
            c.fluid_zone,
            [f.fill.spacing**2 for f in c.fluids],
            c.walls,
            self.scene.core.domain.box,
            self.per,
            self.kernel,
            self.h,
        )

    def component_names(self) -> dict:
        out = {
            "kernel": f"kernel: {self.kernel.name}",
            "density": f"density: {self.density.name}",
            "eos": f"eos: {self.eos.name}",
            "pressure_gradient": f"pressure_gradient: {self.pressure_gradient.name}",
        }
        if self.viscosity is not None:
            out["viscosity"] = f"viscosity: {self.viscosity.name}"
        return out

    def compiled_loops(self):
        return [self.loops]

    @property
    def mod(self):
        """The generated loops' module now called: its serial copy until the parallel one is compiled
        (:class:`quanta.compile.Loops`)."""
        return self.loops.module

    def components_used(self):
        used = [
            ("phase", "sph"),
            ("kernel", self.kernel.name),
            ("density", self.density.name),
            ("eos", self.eos.name),
            ("pressure_gradient", self.pressure_gradient.name),
        ]
        used += [
            (getattr(self, attr).role, getattr(self, attr).name)
            for attr, _, _ in OPTIONAL_SLOTS
            if getattr(self, attr) is not None
        ]
        used += [("wall", m.name) for m in self.wall_models if not getattr(m, "carried", False)]  # carried: the law's
        if self.body_force is not None:
            used.append(("body_force", self.body_force.name))
        if self.periodic is not None:
            used.append(("boundary", "periodic"))
        if self.zones is not None:
            used += [("open_boundary", z.model.name) for z in self.zones.zones]
        return used

    # -- loop interface ---------------------------------------------------------------
    def prime(self):
        self._neighbours()
        if self.summation:
            self._density_sum()
        if self.smoothing is not None:
            self._smoothing()
        if self.zones is not None:
            self._zone_state()
        self._pressure()
        if self.extrapolating:
            self._wall_extrapolate()
            # like the fluid's (m = rho dx^2 of the initial state), an extrapolated wall particle's volume m / rho
            # is its lattice cell: otherwise volumes next to a wall differ by the compression and the pressure terms
            # (p_a sum V_b grad W) pull the fluid onto the wall in proportion to p
            if not self._wall_mass_set:  # once: m = rho0 dx^2 until here
                st = self.store
                wall = (self.extrap[st["kind"]] == 1) & (st["kind"] != self.carried_kind)
                st["m"][wall] *= st["rho"][wall] / self.rho0[st["mat"][wall]]
                self._wall_mass_set = True
        if not self.summation:
            self._density_rate()  # the drho field only: rho is the initial state
        self._rates()
        if self.zones is not None:
            self._zone_hold()

    def stable_dt(self) -> float:
        ts = self.ts
        if ts.fixed is not None:
            return ts.fixed
        st = self.store
        vmax, cmax, amax = self.mod.limits(
            st["v"],
            st["a"],
            st["rho"],
            st["e"] if self.energy is not None else _EMPTY1,
            st["kind"],
            st["mat"],
            self.eos_prm,
        )
        h = self.h if self.smoothing is None else float(st["h"][st["kind"] == 0].min())
        f = self.factors
        dt = f.cfl * h / (cmax + vmax)
        numax = float(self.nu.max())
        if numax > 0:
            dt = min(dt, f.viscous * h * h / numax)
        if self.carried_kind:  # the carried boundary particles' push counts like any other acceleration
            fl = st["kind"] == 0
            amax = max(
                amax, float(np.sqrt(np.max(np.sum((st["a"][fl] + st["a_carried"][fl]) ** 2, axis=1), initial=0.0)))
            )
        if amax > 0:
            dt = min(dt, f.force * math.sqrt(h / amax))
        if ts.max is not None:
            dt = min(dt, ts.max)
        return dt

    #: steps between two vacuum checks (a tear opens over tens of steps; the check costs about one density pass)
    VACUUM_EVERY = 10
    #: a gas's default [sph].limits.vacuum_fill (its description: what was measured)
    VACUUM_FILL = 0.25

    def check(self, step: int, time: float) -> list[str]:
        st = self.store
        lim = self.limits_cfg
        if self.vacuum_fill > 0 and step % self.VACUUM_EVERY == 0:
            self.check_vacuum(step, time)
        events = self.check_walls(step, time)
        while True:
            code, i = I.health(
                st["x"],
                st["v"],
                st["rho"],
                st["kind"],
                self.evolves,
                st["mat"],
                self.rho0,
                self.c0,
                self.lo,
                self.hi,
                self.per[0],
                self.per[1],
                lim.min_density_ratio,
                lim.max_density_ratio,
                lim.max_mach,
            )
            if code == I.OK:
                return events
            fill = self.kernel_fill(i) if code == I.RHO_LOW and st["kind"][i] == 0 else math.inf
            if fill >= lim.splash_fill:
                raise SimulationError(self._blow_up_message(code, i, step, time, fill))
            rho0 = float(self.rho0[st["mat"][i]])
            events.append(
                f"splash particle: set {st.sets[int(st['set'][i])].name!r}, particle id {int(st['id'][i])} "
                f"at step {step}, t = {time:.6g} s, its kernel {fill:.2f} full of liquid (below [sph].limits.splash_fill "
                f"= {lim.splash_fill:g}): density {float(st['rho'][i]):.6g} kg/m^3, below "
                f"[sph].limits.min_density_ratio = {lim.min_density_ratio:g} x rho0, reset to rho0 = {rho0:g}"
            )
            st["rho"][i] = rho0
            self._pressure()  # the frame written after this check shows the reset particle's pressure

    def check_walls(self, step: int, time: float) -> list[str]:
        """Fluid particles past a wall's surface (``leaks.WallGuard``): the messages, and the action of
        ``[sph].limits.wall_leaks`` on them."""
        guard = self.guard
        if not guard.faces:
            return []
        st = self.store
        fluid = st["kind"] == 0
        if self.zones is not None:
            fluid &= st["zone"] == 0
        notes = guard.reflect(st["x"], st["v"], fluid, st["id"], step, time) if guard.action == "reflect" else []
        hits = guard.find(st["x"], fluid)
        if not hits:
            return notes
        sets = st["set"]
        found, rows = guard.report(
            hits, st["id"], st["x"], lambda r: {st.sets[int(k)].name for k in sets[r]}, step, time
        )
        if guard.action == "stop":
            raise SimulationError(found[0] if found else f"walls leak at step {step}, t = {time:.6g} s")
        if guard.action == "remove":
            st.remove(rows)
            st.compact()
            self._version += 1
        return notes + found

    def kernel_isotropy(self) -> np.ndarray:
        """Per particle, how full its kernel is in its emptiest direction (codegen.KERNEL_ISOTROPY; 2 where not
        judged)."""
        st = self.store
        out = np.empty(st["x"].shape[0])
        self.mod.kernel_isotropy(
            *self._grid_args(),
            st["x"],
            st["rho"],
            st["m"],
            st["kind"],
            self.in_sums,
            st["zone"] if self.zones is not None else _EMPTY_INT,
            out,
        )
        return out

    def check_vacuum(self, step: int, time: float) -> None:
        """Stop the run where the gas has torn: a vacuum beside a gas particle, which SPH cannot represent."""
        fill = self.kernel_isotropy()
        i = int(np.argmin(fill))
        if fill[i] >= self.vacuum_fill:
            return
        st = self.store
        mat = int(st["mat"][i])
        x = st["x"][i]
        rho = float(st["rho"][i])
        eta = self.cfg.table.h_over_dx
        floor = (self.kernel.line_density / eta) ** 2
        raise SimulationError(
            f"a vacuum opened in the gas at step {step}, t = {time:.6g} s: particle set "
            f"{st.sets[int(st['set'][i])].name!r}, particle id {int(st['id'][i])} at x = ({x[0]:.4g}, {x[1]:.4g}) m "
            f"(density {rho:.4g} kg/m^3, {rho / self.rho0[mat]:.3g} x rho0) has its kernel {fill[i]:.2f} full in its "
            f"emptiest direction, below [sph].limits.vacuum_fill = {self.vacuum_fill:g}. The gas is expanding toward "
            "a vacuum faster than the particles can follow: SPH cannot represent it, and going on would be wrong "
            f"physics. In a planar expansion the particles' density stops at about {floor:.2g} of where it started "
            f"({self.kernel.name}, h_over_dx = {eta:g}; it falls as 1 / h_over_dx^2) and the gas tears beyond it "
            "(measured on Toro's 123 problem: examples/shock_tube/README.md). A finer spacing does not help; a larger "
            "[sph].h_over_dx lowers the limit; a sharp velocity jump in the initial state tears the gas as it starts "
            "(smooth it over a spacing, e.g. with tanh). [sph].limits.vacuum_fill = 0 lets the run go on."
        )

    def kernel_fill(self, i: int) -> float:
        """How full of liquid particle ``i``'s kernel is: sum of m_b / rho0_b W(r_ab, h) over the fluid particles b
        (of any fluid, itself included; wall particles not counted) within its support, nearest periodic images:
        1 inside the liquid, 0.67-0.79 at a flat free surface or a wall, 0.45-0.62 at a square corner, W(0) dx^2
        (0.14-0.27) alone (cubic spline, Wendland C2, h = 1.3-2 dx). A few particles that splashed into a wall's
        layers have a kernel full of wall particles but little liquid (the dam break: three of them, 0.37)."""
        st = self.store
        r = self.distances_to(st["x"][i])
        h = float(st["h"][i]) if self.smoothing is not None else self.h
        near = np.nonzero((r < self.kernel.support * h) & (st["kind"] == 0))[0]
        volume = st["m"][near] / self.rho0[st["mat"][near]]
        W = self.kernel.W  # the loops' own kernel function (a rare call: a few dozen neighbours)
        return float(sum(v * W(float(rb), h) for v, rb in zip(volume, r[near])))

    def distances_to(self, point) -> np.ndarray:
        """Every particle's distance to ``point`` (m), to the nearest periodic image."""
        d = self.store["x"] - point
        for axis in range(2):
            if self.per[axis]:
                d[:, axis] -= self.length[axis] * np.round(d[:, axis] / self.length[axis])
        return np.hypot(d[:, 0], d[:, 1])

    def _blow_up_message(self, code, i, step, time, fill=math.inf) -> str:
        st = self.store
        set_name = st.sets[int(st["set"][i])].name
        pid = int(st["id"][i])
        mat = int(st["mat"][i])
        lim = self.limits_cfg
        x = st["x"][i]
        v = st["v"][i]
        rho = st["rho"][i]
        what = {
            I.NONFINITE_X: f"position x = ({x[0]:.4g}, {x[1]:.4g}) m is not finite",
            I.NONFINITE_V: f"velocity v = ({v[0]:.4g}, {v[1]:.4g}) m/s is not finite",
            I.NONFINITE_RHO: f"density rho = {rho} is not finite",
            I.RHO_LOW: f"density rho = {rho:.6g} kg/m^3 is {rho / self.rho0[mat]:.3g} x rho0, below "
            f"[sph].limits.min_density_ratio = {lim.min_density_ratio:g}, in the liquid (its kernel "
            f"{fill:.2f} full of liquid, at least [sph].limits.splash_fill = {lim.splash_fill:g})",
            I.RHO_HIGH: f"density rho = {rho:.6g} kg/m^3 is {rho / self.rho0[mat]:.3g} x rho0, above "
            f"[sph].limits.max_density_ratio = {lim.max_density_ratio:g}",
            I.TOO_FAST: f"speed |v| = {math.hypot(*v):.4g} m/s exceeds [sph].limits.max_mach = {lim.max_mach:g} "
            f"times c0 = {self.c0[mat]:.4g} m/s",
            I.LEFT_DOMAIN: f"position x = ({x[0]:.4g}, {x[1]:.4g}) m left the domain box on a non-periodic side",
        }[code]
        return (
            f"numerical blow-up at step {step}, t = {time:.6g} s: particle set {set_name!r}, particle id {pid}: "
            f"{what}. Usual causes: a time step above the stable limit ([sph].time_step, [time_step].fixed), "
            "a sound speed too low for the flow, or particles escaping through a wall."
        )

    # -- state ------------------------------------------------------------------------
    def snapshot(self):
        """Every field of every active particle, the count and next id, the smoothing grid, the filter and
        deletion counters: a restore continues bit for bit."""
        return {
            "store": self.store.snapshot(),
            "rc": self.rc,
            "cell_h": self.cell_h,
            "filter_count": self._filter_count,
            "wall_mass_set": self._wall_mass_set,
            "deleted": self.deleted.copy(),
            "zones": self.zones.snapshot() if self.zones is not None else None,
            "guard": self.guard.snapshot(),
        }

    def restore(self, snap) -> None:
        self.store.restore(snap["store"])
        self.rc = snap["rc"]
        self._use_grid(snap.get("cell_h", self.h))
        self._filter_count = snap["filter_count"]
        self._wall_mass_set = snap["wall_mass_set"]
        self.deleted[...] = snap["deleted"]
        if self.zones is not None:
            self.zones.restore(snap["zones"])
        self.guard.restore(snap.get("guard"))
        self._version += 1  # the cells are rebuilt at the next step's neighbour stage, before any pair loop

    # -- particles that come and go ------------------------------------------------------
    def add_particles(self, set_name: str, x, v=None, rho=None, e=None, m=None) -> np.ndarray:
        """Add fluid particles to a set during a run (inflow); returns their new ids.

        ``x`` (k, 2) m; ``v`` (k, 2) m/s (default 0); ``rho`` kg/m^3 (default the fluid's rho0); ``e`` J/kg (default
        the EOS's reference energy); ``m`` kg per m (default rho0 dx^2).  They take part from the next cell rebuild.
        """
        st = self.store
        info = next((s for s in st.sets if s.name == set_name), None)
        if info is None or info.kind != "fluid":
            raise ValueError(
                f"no fluid set named {set_name!r}; fluids: {[s.name for s in st.sets if s.kind == 'fluid']}"
            )
        fi = info.index  # fluids come first: set index = material index
        x = np.asarray(x, np.float64).reshape(-1, 2)
        k = x.shape[0]
        rho0 = self.rho0[fi]
        dx = self.cfg.fluids[fi].fill.spacing
        values = {
            "x": x,
            "v": 0.0 if v is None else v,
            "rho": rho0 if rho is None else rho,
            "m": rho0 * dx * dx if m is None else m,
            "set": info.index,
            "mat": fi,
            "kind": 0,
        }
        if self.energy is not None:
            values["e"] = self.eos.reference_energy(rho0) if e is None else e
        if self.smoothing is not None:
            values["h"] = self.h
        rows = st.add(k, **values)
        self._version += 1
        return st["id"][rows].copy()

    # -- views (coupling) ----------------------------------------------------------------
    def views(self):
        return {s.name: ParticleView(self, s.name, s.kind, rotates=False) for s in self.store.sets}

    def _set_rows(self, set_name):
        index = next(s.index for s in self.store.sets if s.name == set_name)
        return np.nonzero(self.store["set"] == index)[0]

    def rows_of(self, ids) -> np.ndarray:
        """Current rows of particles given by id (an id that is gone is an error)."""
        st = self.store
        if self._row_version != self._version or self._row_of is None or self._row_of.shape[0] < st.next_id:
            self._row_of = np.full(st.next_id, -1, np.int64)
            self._row_of[st["id"]] = np.arange(st.n)
            self._row_version = self._version
        rows = self._row_of[ids]
        if (rows < 0).any():
            raise KeyError(f"particle ids no longer present: {np.asarray(ids)[rows < 0][:5].tolist()}")
        return rows

    def view_data(self, set_name):
        st = self.store
        rows = self._set_rows(set_name)
        z = np.zeros(rows.shape[0])
        h = st["h"][rows].copy() if self.smoothing is not None else np.full(rows.shape[0], self.h)
        return SetData(
            st["id"][rows].copy(),
            st["x"][rows].copy(),
            st["v"][rows].copy(),
            st["m"][rows].copy(),
            h,
            z,
            z.copy(),
            st["rho"][rows].copy(),
        )

    def clear_coupling(self):
        st = self.store
        if "f_couple" not in st:
            st.add_field(FIELDS["f_couple"])
            self.permuted.append("f_couple")
        st["f_couple"][...] = 0.0

    def view_add_force(self, set_name, ids, force, torque):
        if "f_couple" not in self.store:
            self.clear_coupling()
        np.add.at(self.store["f_couple"], self.rows_of(ids), force)  # torques: SPH particles do not rotate

    def view_remove(self, set_name, ids):
        st = self.store
        st.remove(self.rows_of(ids))
        st.compact()
        self._version += 1

    def view_resolution(self, set_name):
        info = next((s for s in self.store.sets if s.name == set_name), None)
        if info is None or info.kind != "fluid":
            return None
        return {
            "spacing": float(self.cfg.fluids[info.index].fill.spacing),
            "support": float(self.rc),
            "period": tuple(float(self.length[k]) if self.per[k] else None for k in range(2)),
        }

    def view_capability(self, set_name, name):
        """``"boundary_particles"`` for a fluid set: a :class:`~quanta_sph.hosting.BoundaryHost`."""
        info = next((s for s in self.store.sets if s.name == set_name), None)
        if name == CAPABILITY and info is not None and info.kind == "fluid":
            return BoundaryHost(self, set_name)
        return None

    def add_carried(self, set_name, name, x, volume, velocity_code, clamp_negative, pressure_code=0.0) -> np.ndarray:
        """Boundary particles of fluid ``set_name`` carried by another phase (:mod:`quanta_sph.hosting`): a new
        wall set ``name``; returns their ids."""
        st = self.store
        info = next(s for s in st.sets if s.name == set_name)
        if not self.carried_kind:
            raise ValueError(
                "this SPH phase was not prepared for boundary particles: the coupling law must declare "
                f"needs = ({CAPABILITY!r},)"
            )
        if any(s.name == name for s in st.sets):
            raise ValueError(f"a particle set named {name!r} exists already")
        fi = info.index
        rho0 = self.rho0[fi]
        index = len(st.sets)
        values = {
            "x": x,
            "v": 0.0,
            "rho": rho0,
            "m": rho0 * volume,
            "vol": volume,
            "set": index,
            "mat": fi,
            "kind": self.carried_kind,
        }
        if self.energy is not None:
            values["e"] = self.eos.reference_energy(rho0)
        if self.smoothing is not None:
            values["h"] = self.h
        rows = st.add(x.shape[0], **values)
        st.sets.append(
            SetInfo(
                name,
                index,
                "wall",
                ("x", "v", "m", "id", "rho", "p", "f_react"),
                {"model": "carried", "fluid": set_name},
            )
        )
        width = max(3, self.set_prm.shape[1])
        row = np.zeros((1, width))
        row[0, 0] = 1.0 if clamp_negative else 0.0
        row[0, 1] = velocity_code  # hosting.WALL_VELOCITIES
        row[0, 2] = pressure_code  # hosting.PRESSURE_EXTRAPOLATIONS
        if pressure_code > 0.5:  # the walls pass reads the fluid's accelerations of the last step: they follow the rows
            self.permuted += [k for k in ("a", "a_carried") if k not in self.permuted]
        self.set_prm = np.vstack([np.pad(self.set_prm, ((0, 0), (0, width - self.set_prm.shape[1]))), row])
        self.set_prm_rows.append(row[0])
        self.deleted = np.append(self.deleted, 0)
        self._version += 1
        return st["id"][rows].copy()

    def view_force(self, set_name):
        st = self.store
        rows = self._set_rows(set_name)
        f = st["f_couple"][rows].copy() if "f_couple" in st else np.zeros((rows.shape[0], 2))
        return st["id"][rows].copy(), f, np.zeros(rows.shape[0])

    # -- output -----------------------------------------------------------------------
    def layout(self) -> dict:
        st = self.store
        return {s.name: {f: (st.specs[f].shape, st.specs[f].dtype) for f in s.output_fields} for s in st.sets}

    def history(self) -> dict:
        """Scalars recorded by ``[run].history_every...``: mass (kg per m of thickness), momentum
        (kg m/s) and kinetic energy (J) of each fluid set, for conservation checks."""
        st = self.store
        sets, m, v = st["set"], st["m"], st["v"]
        out = {}
        for s in st.sets:
            if s.kind != "fluid":
                continue
            sel = sets == s.index
            mv = m[sel, None] * v[sel]
            out.update(
                {
                    f"{s.name}.mass": float(m[sel].sum()),
                    f"{s.name}.momentum_x": float(mv[:, 0].sum()),
                    f"{s.name}.momentum_y": float(mv[:, 1].sum()),
                    f"{s.name}.kinetic_energy": float(0.5 * np.sum(mv * v[sel])),
                    f"{s.name}.count": int(np.count_nonzero(sel)),
                }
            )
            if self.leaving == "delete":
                out[f"{s.name}.deleted"] = int(self.deleted[s.index])
        if self.zones is not None:
            out.update(self.zones.history())
        out.update(self.guard.history())
        for pr in self.cfg.probes:
            out[f"{pr.name}.{pr.quantity}"] = self.probe(pr)
        return out

    def history_units(self) -> dict:
        """The unit of each series :meth:`history` records (per metre of thickness where the quantity is)."""
        out = {}
        for s in self.store.sets:
            if s.kind != "fluid":
                continue
            out.update({f"{s.name}.{q}": u for q, u in FLUID_HISTORY_UNITS.items()})
            if self.leaving == "delete":
                out[f"{s.name}.deleted"] = "-"
        if self.zones is not None:
            out.update(self.zones.history_units())
        out.update(self.guard.history_units())
        for pr in self.cfg.probes:
            out[f"{pr.name}.{pr.quantity}"] = PROBE_UNITS[pr.quantity]
        return out

    def probe(self, pr) -> float:
        """A ``[[probe]]``'s reading: the Shepard-normalised kernel average of its quantity over its fluid's
        particles (open-boundary zones' too) and, for the pressure and density, the particles of the walls that
        extrapolate that fluid's (Adami's: their pressure is the fluid's field carried past the surface, so a
        point on a wall reads the surface's value, not the one-sided mean half a kernel inside), within its radius
        (the kernel stretched to it: default the kernel's support at the scene's h); nan with no particle there."""
        st = self.store
        fi = [f.name for f in self.cfg.fluids].index(pr.fluid) if pr.fluid else 0
        sets = [next(s.index for s in st.sets if s.kind == "fluid" and s.name == self.cfg.fluids[fi].name)]
        if pr.quantity in ("p", "rho"):
            sets += [
                s.index
                for s in st.sets
                for ws in self.cfg.walls
                if s.name == ws.config.name and ws.model.extrapolates and ws.fluid_index == fi
            ]
        support = self.kernel.support * self.h
        radius = pr.radius or support
        r = self.distances_to(np.asarray(pr.at, float))
        near = np.nonzero((r < radius) & np.isin(st["set"], sets))[0]
        if near.size == 0:
            return float("nan")
        h = self.h * radius / support
        w = np.array([self.kernel.W(float(rb), h) for rb in r[near]]) * st["m"][near] / st["rho"][near]
        value = {
            "p": lambda: st["p"][near],
            "rho": lambda: st["rho"][near],
            "vx": lambda: st["v"][near, 0],
            "vy": lambda: st["v"][near, 1],
        }[pr.quantity]()
        total = float(w.sum())
        return float(np.dot(w, value) / total) if total > 0 else float("nan")

    def frame(self) -> dict:
        st = self.store
        out = {}
        sets = st["set"]
        for s in st.sets:
            idx = np.nonzero(sets == s.index)[0]
            idx = idx[np.argsort(st["id"][idx], kind="stable")]
            out[s.name] = {f: st[f][idx] for f in s.output_fields}
        return out
