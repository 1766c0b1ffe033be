"""The SPH passes generated from the pair terms and passes the scene's components declare (:mod:`.terms`): the
accelerations pass, the density-rate pass, the gather passes components declare for themselves, the density
scheme's density passes (summation, Shepard filter: :func:`density_pass_source`) and the extrapolating wall
models' state pass (:func:`wall_state_source`).

``rates_source`` writes the body of ``rates`` (one gather loop: for each fluid particle a, its sums over its
neighbours b, one branch per neighbour class: fluid, each wall model's particles, carried boundary particles)
and of ``carried_reaction`` (the force on each carried boundary particle: minus the sum over its fluid
neighbours a of m_a times the acceleration the same terms give a). Each term is called where its declaration
says it acts, with the loop's expressions for the names it reads; its ``adds`` are added to a's sums in the
order of the terms. The result keeps the placeholders ``{NEIGHBOURS}``, ``{CA}``, ``{CB}``, ``{EA}``, ``{EB}``
and ``{CARRIED_CELLS}``, ``{CUT}`` that :func:`quanta_sph.codegen.generate` fills for every pass alike.
"""

from __future__ import annotations

from .terms import PAIR_NAMES, PairTerm, ordered, substitute

#: the loop over the cells (in the order that balances the threads) and over particle a in each
CELL_LOOP = """\
    for k in prange(ncx * ncy):
        c = corder[k]  # cells in an order that gives each thread its share of the particles
        cx = c % ncx
        cy = c // ncx
        for ia in range(cell_start[c], cell_start[c + 1]):
"""

#: particle a's own quantities, loaded once before its neighbour loop
A_LOADS = """\
            xa = x[ia, 0]
            ya = x[ia, 1]
            vxa = v[ia, 0]
            vya = v[ia, 1]
            rhoa = rho[ia]
            pa = p[ia]
            ma = m[ia]
            mata = mat[ia]
"""

#: a's sums in the loop, by the name terms add to
SUM_LOCALS = {
    "acc.x": "axs",
    "acc.y": "ays",
    "de": "des",
    "divv": "dvs",
    "xsph.x": "xsx",
    "xsph.y": "xsy",
    "shift.x": "shx",
    "shift.y": "shy",
}

RATES_HEAD = """
@njit(parallel=True, cache=True)
def rates(cell_start, corder, ncx, ncy, per_x, per_y, lx, ly, rc2, h, hh, hc, gp, x, v, rho, p, cs, m, kind, mat, eos_prm, setx, wn, wd,
          mu_mat, visc_prm, set_prm, bf_prm, xsph_prm, e, divv_in, heat_prm, shift_prm, vt, ow, acc, dvx, de, divv_out, dr, ac{EXTRA}):
{CELL_LOOP}            ka = kind[ia]
            if ka != 0:
                acc[ia, 0] = 0.0
                acc[ia, 1] = 0.0
                continue
{A_LOADS}            mua = mu_mat[mata]
{INITS}{CARRIED_INIT}{NEIGHBOURS}                        kb = kind[ib]
                        r = math.sqrt(r2)
                        F = kernel_F(r, hp)
                        mb = m[ib]
                        if kb == 0:
                            rhob = rho[ib]
                            vx = vxa - v[ib, 0]
                            vy = vya - v[ib, 1]
"""

#: a fixed or moving wall of another fluid shows a its density from a's EOS (and a mass of its volume)
SEEN = """\
                            rhob = rho[ib]
                            if mat[ib] != mata:
                                mb, rhob = wall_seen_by(mb, rhob, p[ib], {EB}, eos_prm[mata])
"""

RATES_TAIL = """\
            if ka == 0:
{BODY}
                acc[ia, 0] = axs
                acc[ia, 1] = ays
{STORES}"""

BODY = """\
                bx, by = body_accel(xa, ya, bf_prm)
                axs += bx
                ays += by
"""

#: what each sum of a becomes (the sums no term adds to are not stored)
STORES = {
    "xsph.x": "                dvx[ia, 0] = xsx\n                dvx[ia, 1] = xsy\n",
    "de": "                de[ia] = des\n",
    "divv": "                divv_out[ia] = -dvs / rhoa\n",
    "shift.x": "                dsx, dsy = shift_step(shx, shy, {HA}, shift_prm)\n"
    "                dr[ia, 0] = dsx\n                dr[ia, 1] = dsy\n",
}

CARRIED_REACTION = '''
@njit(parallel=True, cache=True)
def carried_reaction(cell_start, corder, ncx, ncy, per_x, per_y, lx, ly, rc2, h, hh, hc, gp, x, v, rho, p, cs, m, kind, mat, eos_prm,
                     mu_mat, visc_prm, e, divv_in, vt, ow, kc, fr{EXTRA}):
    """Force (N/m) the fluid exerts on each carried boundary particle (kind kc): minus the sum over its fluid
    neighbours a of m_a times the acceleration the pair gives a in the rates loop (the same pair terms)."""
    for k in prange(ncx * ncy):
        c = corder[k]  # cells in an order that gives each thread its share of the particles
        cx = c % ncx
        cy = c // ncx
        for ib in range(cell_start[c], cell_start[c + 1]):
            if kind[ib] != kc:
                continue
            xw = x[ib, 0]
            yw = x[ib, 1]
            frx = 0.0
            fry = 0.0
{CARRIED_CELLS}                    for ia in range(cell_start[nc], cell_start[nc + 1]):
                        if kind[ia] != 0:
                            continue
                        rx = x[ia, 0] + sx - xw
                        ry = x[ia, 1] + sy - yw
                        r2 = rx * rx + ry * ry
{CUT}                        r = math.sqrt(r2)
                        F = kernel_F(r, hp)
                        mb = m[ib]
                        ma = m[ia]
                        rhoa = rho[ia]
                        pa = p[ia]
                        mata = mat[ia]
                        mua = mu_mat[mata]
                        vxa = v[ia, 0]
                        vya = v[ia, 1]
{PAIR}                        frx -= ma * cax
                        fry -= ma * cay
            fr[ib, 0] = frx
            fr[ib, 1] = fry
'''

#: the loop's expression of each pair name, the same in every branch
COMMON = {
    "rx": "rx",
    "ry": "ry",
    "r2": "r2",
    "r": "r",
    "h": "hp",
    "F": "F",
    "W": "kernel_W(r, hp)",
    "m_a": "ma",
    "rho_a": "rhoa",
    "p_a": "pa",
    "cs_a": "{CA}",
    "mu_a": "mua",
    "m_b": "mb",
    "rho_b": "rhob",
    "p_b": "p[ib]",
    "divv_a": "divv_in[ia]",
    "divv_b": "divv_in[ib]",
    "mat_a": "mata",
    "mat_b": "mat[ib]",
    "vol_a": "(ma / rhoa)",
    "vol_b": "(mb / rhob)",
    "vx_b": "v[ib, 0]",
    "vy_b": "v[ib, 1]",
}
#: ... and what differs between fluid neighbours, fixed walls and carried boundary particles
FLUID = {"cs_b": "{CB}", "mu_b": "mu_mat[mat[ib]]", "vx": "vx", "vy": "vy", "vsx": "vx", "vsy": "vy"}
WALL = {
    "cs_b": "{CA}",
    "mu_b": "mua",
    "vx": "(vxa - v[ib, 0])",
    "vy": "(vya - v[ib, 1])",
    "vsx": "(vxa - wvx)",
    "vsy": "(vya - wvy)",
}
CARRIED = {
    "cs_b": "{CA}",
    "mu_b": "mua",
    "vx": "(vxa - v[ib, 0])",
    "vy": "(vya - v[ib, 1])",
    "vsx": "svx",
    "vsy": "svy",
}
#: ... which a carried pair computes first (walls.carried_slip: the state pass's velocity, or the normal part)
CARRIED_SLIP = (
    "                            svx, svy = carried_slip(vxa, vya, v[ib, 0], v[ib, 1], vt[ib, 0], vt[ib, 1], "
    "ow[ib, 0], ow[ib, 1], rx, ry)\n"
)

I = " " * 28  # noqa: E741 (short on purpose: it starts most lines of generated code); the indentation of a pair's code in the rates loop


class Emitter:
    """Names the terms' functions in the generated module and writes the lines of a branch; collects the
    arguments the pass needs beyond its fixed ones (``extra``: ("prm", owner class) for a term whose parameter
    row is its component's own, ``prm = "own"``; ("field", name) for a field a gather pass declared)."""

    def __init__(self, energy: bool, prefix: str, fields=()):
        self.prefix = prefix  # (each pass's own: the module holds every pass's names)
        self.aliases: dict[tuple, str] = {}
        self.imports: list[str] = []
        self.deps: list[type] = []
        self.energy = energy
        self.fields = tuple(fields)
        self.extra: list[tuple[str, object]] = []

    def argument(self, kind: str, key) -> str:
        """The pass's argument for an extra parameter row or field (added to the signature once)."""
        if (kind, key) not in self.extra:
            self.extra.append((kind, key))
        return key if kind == "field" else f"{self.prefix}_prm{self.extra.index((kind, key))}"

    def row(self, term: PairTerm) -> str:
        return self.argument("prm", term.owner) if term.prm == "own" else term.prm

    def finish(self, gp) -> str:
        """The generated module's name of a pass's ``finish`` function."""
        return self.alias(PairTerm(gp.finish, gp.owner, gp.finish))

    def signature(self) -> str:
        return "".join(f", {self.argument(k, key)}" for k, key in self.extra)

    def alias(self, term: PairTerm) -> str:
        key = (term.owner, term.attr)
        if key not in self.aliases:
            k = len(self.aliases)
            name = f"{self.prefix}{k}_{term.attr}"
            self.imports.append(f"from {term.owner.__module__} import {term.owner.__qualname__} as _{self.prefix}{k}")
            self.imports.append(f"{name} = _inline(_{self.prefix}{k}.{term.attr})")
            self.deps.append(term.owner)
            self.aliases[key] = name
        return self.aliases[key]

    def names(self, branch: dict) -> dict:
        e = {"e_a": "e[ia]", "e_b": "e[ib]"} if self.energy else {"e_a": "0.0", "e_b": "0.0"}
        return {**COMMON, **branch, **e, **self.field_names()}

    def field_names(self) -> dict:
        """``<field>_a``, ``<field>_b`` of the fields gather passes declared (their arrays become arguments when
        read)."""
        return {f"{f}_{s}": _FieldRef(self, f, i) for f in self.fields for s, i in (("a", "ia"), ("b", "ib"))}

    def terms(self, terms, names: dict, acc_to=None, indent: str = I, sums=None) -> str:
        """The lines of ``terms`` (ordered) with ``names`` (to which it adds what the terms return, for the terms
        after them); ``acc_to`` (x, y): the acceleration sums go to these pair locals (assigned by the first
        term, added to by the next) instead of a's sums; ``sums``: the loop's locals of the sums (default the
        accelerations pass's)."""
        sums = SUM_LOCALS if sums is None else sums
        out, first = [], {"acc.x": True, "acc.y": True}
        for t in terms:
            if t.function is not None:
                locs = [f"t_{n}" for n in t.returns]
                args = ", ".join(self.row(t) if n == "prm" else str(names[n]) for n in t.reads())
                out.append(f"{indent}{', '.join(locs)} = {self.alias(t)}({args})\n")
            names.update({n: f"t_{n}" for n in t.returns})
            for s, expr in t.adds:
                value = substitute(expr, names)
                if acc_to is not None and s in first:
                    target = acc_to[0] if s == "acc.x" else acc_to[1]
                    out.append(f"{indent}{target} {'=' if first[s] else '+='} {value}\n")
                    first[s] = False
                else:
                    out.append(f"{indent}{sums[s]} += {value}\n")
        return "".join(out)


def zeroed(sums: dict) -> str:
    """The lines that start a particle's sums (their loop locals, ``sums``' values) at zero."""
    return "".join(f"            {v} = 0.0\n" for v in sums.values())


class _FieldRef:
    """``field[ia]`` in the loop; declaring its array an argument of the pass when the code is written."""

    def __init__(self, em: Emitter, field: str, index: str):
        self.em, self.field, self.index = em, field, index

    def __str__(self) -> str:
        return f"{self.em.argument('field', self.field)}[{self.index}]"


def usable(terms, on: str, fields=()) -> list[PairTerm]:
    """The terms acting on neighbour class ``on``, optional ones left out where a name they read is returned by
    no term before them."""
    kept, given = [], set()
    own = {f"{f}_{s}" for f in fields for s in "ab"}
    for t in ordered(terms):
        if on not in t.on:
            continue
        missing = t.needs() - set(PAIR_NAMES) - given - set(t.returns) - own
        if missing and t.optional:
            continue
        t.check(given | own)
        kept.append(t)
        given |= set(t.returns)
    return kept


def rates_source(terms, wall_models, *, energy: bool, body_force: bool, carried_kinds, fields=()):
    """(source of ``rates`` and, with carried boundary particles, ``carried_reaction``; import lines; classes the
    source depends on; the extra arguments both take after their fixed ones, :class:`Emitter`) for the pair
    terms ``terms`` of the scene's components, ``wall_models`` in kind order (kind k = index + 1, each adding
    its own terms in its branch) and the ``fields`` gather passes declared."""
    em = Emitter(energy, "rates", fields)
    fluid = usable(terms, "fluid", fields)
    used = {s for t in fluid for s, _ in t.adds}
    body = [em.terms(fluid, em.names(FLUID))]
    reaction = None
    for k, model in enumerate(wall_models, start=1):
        body.append(f"                        elif kb == {k}:\n")
        if k in carried_kinds:
            pair = usable(terms, "carried", fields)
            # the pair's acceleration first (its total is kept per pair, for the reaction), then the other terms
            acc = [t for t in pair if any(s.startswith("acc.") for s, _ in t.adds)]
            rest = [t for t in pair if t not in acc]
            names = em.names(CARRIED)
            slip = ""
            if any({"vsx", "vsy"} & t.needs() for t in pair):
                slip = CARRIED_SLIP
                if "carried_slip = _inline(_carried_slip)" not in em.imports:
                    from .walls import CarriedWall

                    em.imports += [
                        "from quanta_sph.walls import carried_slip as _carried_slip",
                        "carried_slip = _inline(_carried_slip)",
                    ]
                    em.deps.append(CarriedWall)
            head = SEEN + slip + em.terms(acc, names, acc_to=("cax", "cay"))
            body.append(head + f"{I}amx += cax\n{I}amy += cay\n" + em.terms(rest, names))
            used |= {s for t in pair for s, _ in t.adds}
            reaction = "".join(line[4:] + "\n" for line in head.splitlines())  # one loop level shallower
            continue
        own = ordered(
            usable(terms, "wall", fields)
            + (usable(terms, "pressure_wall", fields) if model.in_pressure else [])
            + [t for t in model.pair_terms()]
        )
        branch = SEEN if model.in_pressure else f"{I}rhob = rhoa\n"
        if any({"vsx", "vsy"} & t.needs() for t in own):
            geom = "wn[ib, 0], wn[ib, 1], wd[ib]" if model.needs_geometry else "0.0, 0.0, 0.0"
            vb = "vt" if model.extrapolates else "v"
            branch += (
                f"{I}wvx, wvy = wall{k}_velocity(vxa, vya, {vb}[ib, 0], {vb}[ib, 1], {geom}, rx, ry, "
                "set_prm[setx[ib]])\n"
            )
        body.append(branch + em.terms(own, em.names(WALL)))
        used |= {s for t in own for s, _ in t.adds}
    inits = "".join(f"            {SUM_LOCALS[s]} = 0.0\n" for s in SUM_LOCALS if s in used or s.startswith("acc."))
    stores = "".join(v for s, v in STORES.items() if s in used)
    tail = RATES_TAIL.replace("{BODY}\n", BODY if body_force else "").replace(
        "{STORES}",
        ("                ac[ia, 0] = amx\n                ac[ia, 1] = amy\n" if carried_kinds else "") + stores,
    )
    source = (
        RATES_HEAD.replace("{CELL_LOOP}", CELL_LOOP)
        .replace("{A_LOADS}", A_LOADS)
        .replace("{INITS}", inits)
        .replace("{CARRIED_INIT}", "            amx = 0.0\n            amy = 0.0\n" if carried_kinds else "")
        + "".join(body)
        + tail
    )
    if reaction is not None:
        source += CARRIED_REACTION.replace("{PAIR}", reaction)
    return source.replace("{EXTRA}", em.signature()), em.imports, em.deps, em.extra


DENSITY_RATE = '''
@njit(parallel=True, cache=True)
def density_rates(cell_start, corder, ncx, ncy, per_x, per_y, lx, ly, rc2, h, hh, hc, gp, x, v, rho, p, e, m, kind, mat, eos_prm, in_sums,
                  evolves, bf_prm, diff_prm, drho):
    """d(rho_a)/dt of fluid particles and evolving wall particles, from the velocities of the
    half step (the leapfrog treats rho like a position: see integrate.py)."""
{CELL_LOOP}            ka = kind[ia]
            if evolves[ka] == 0:
                drho[ia] = 0.0
                continue
{A_LOADS}            drs = 0.0
{REFERENCE}{NEIGHBOURS}                        kb = kind[ib]
                        if kb != 0 and (ka != 0 or in_sums[kb] == 0):
                            continue
                        mb = m[ib]
                        rhob = rho[ib]
{SAME}                        if kb != 0 and mat[ib] != mata:
                            mb, rhob = wall_seen_by(mb, rhob, p[ib], {EB}, eos_prm[mata])
{OTHERS}            drho[ia] = drs
'''

#: a's fluid's reference c0 and rho0, its compressibility rho_a / c_a^2 (c_a its EOS's sound speed at rho_a) and the
#: body force at a, for terms that read them
REFERENCE = """\
            ca = eos_prm[mata][1]
            rho0a = eos_prm[mata][0]
            csa = eos_sound_speed(rhoa, {EA}, eos_prm[mata])
            hyda = rhoa / (csa * csa)
{GRAVITY}"""

DENSITY_NAMES = {
    "rx": "rx",
    "ry": "ry",
    "r2": "r2",
    "h": "hp",
    "m_b": "mb",
    "rho_a": "rhoa",
    "rho_b": "rhob",
    "mat_a": "mata",
    "mat_b": "mat[ib]",
    "vr": "((vxa - v[ib, 0]) * rx + (vya - v[ib, 1]) * ry)",
    "vol_b": "(mb / rhob)",
    "rho0_a": "rho0a",
    "c0_a": "ca",
    "drho_hydro": "(-hyda * (gx * rx + gy * ry))",
    "F": "kernel_F(math.sqrt(r2), hp)",
    "W": "kernel_W(math.sqrt(r2), hp)",
    "vx_b": "v[ib, 0]",
    "vy_b": "v[ib, 1]",
}


def density_rate_source(terms, *, body_force: bool) -> tuple[str, list, list]:
    """(source of ``density_rates``; import lines; classes) for the density-rate terms of the scene: those on
    ``same_fluid`` between fluid particles of one fluid (before a wall of another fluid is seen through a's EOS),
    the others against fluid particles and in-sum walls."""
    em = Emitter(False, "density")
    terms = [t for t in terms if t.passname == "density_rate"]
    same = usable(terms, "same_fluid")
    others = usable(terms, "fluid")
    if any(t not in others for t in usable(terms, "pressure_wall")):
        raise ValueError("a density-rate term acts on in-sum walls but not on fluid particles: not supported")
    reference = any({"rho0_a", "c0_a", "drho_hydro"} & t.needs() for t in same + others)
    gravity = (
        "            gx, gy = body_accel(xa, ya, bf_prm)\n"
        if body_force
        else "            gx = 0.0\n            gy = 0.0\n"
    )
    block = ""
    if same:
        block = "                        if ka == 0 and kb == 0 and mat[ib] == mata:\n" + em.terms(
            same, dict(DENSITY_NAMES), sums={"drho": "drs"}
        )
    source = (
        DENSITY_RATE.replace("{CELL_LOOP}", CELL_LOOP)
        .replace("{A_LOADS}", A_LOADS)
        .replace("{REFERENCE}", REFERENCE.replace("{GRAVITY}", gravity) if reference else "")
        .replace("{SAME}", block)
        .replace("{OTHERS}", em.terms(others, dict(DENSITY_NAMES), indent=" " * 24, sums={"drho": "drs"}))
    )
    return source, em.imports, em.deps


GATHER_PASS = '''
@njit(parallel=True, cache=True)
def pass_{NAME}(cell_start, corder, ncx, ncy, per_x, per_y, lx, ly, rc2, h, hh, hc, gp, x, v, rho, p, m, kind, mat, e{EXTRA}):
    """{DOC}"""
{CELL_LOOP}            if kind[ia] != 0:
{ZERO}                continue
{A_LOADS}{INITS}{NEIGHBOURS}                        if kind[ib] != 0:
                            continue
                        r = math.sqrt(r2)
                        F = kernel_F(r, hp)
                        mb = m[ib]
                        rhob = rho[ib]
                        vx = vxa - v[ib, 0]
                        vy = vya - v[ib, 1]
{TERMS}            {RESULTS} = {FINISH}({ARGS})
{STORE}'''

#: pair names a gather pass does not have (it runs before the accelerations, over fluid neighbours only)
NOT_IN_GATHER = ("cs_a", "cs_b", "mu_a", "mu_b", "divv_a", "divv_b")


#: what a gather pass's finish may read besides its sums and prm: particle a's own quantities
FINISH_NAMES = {"h": "{HA}", "m_a": "ma", "rho_a": "rhoa", "p_a": "pa", "mat_a": "mata", "vol_a": "(ma / rhoa)"}


def gather_pass_source(gp, *, energy: bool):
    """(source of ``pass_<name>``; import lines; classes; its extra arguments: the component's parameter row where
    its terms or finish read it, and its fields' arrays) for a component's :class:`quanta_sph.terms.GatherPass`."""
    gp.check()
    em = Emitter(energy, f"pass_{gp.name}")
    names = {k: v for k, v in em.names(FLUID).items() if k not in NOT_IN_GATHER}
    sums = {s: f"s_{s}" for s in gp.sums}
    terms = []
    for t in ordered(gp.terms):
        t.check({n for u in terms for n in u.returns}, sums=gp.sums)
        terms.append(t)
    body = em.terms(terms, dict(names), indent=" " * 24, sums=sums)
    finish = em.finish(gp)
    at_a = {**FINISH_NAMES, "e_a": "e[ia]" if energy else "0.0"}
    unknown = [n for n in gp.finish_reads() if n not in sums and n not in at_a and n != "prm"]
    if unknown:
        raise ValueError(
            f"pass {gp.name}: its finish reads {unknown}: neither its sums {gp.sums} nor one of "
            f"a's own quantities {sorted(at_a)} or prm"
        )
    args = ", ".join(
        sums[n] if n in sums else em.argument("prm", gp.owner) if n == "prm" else at_a[n] for n in gp.finish_reads()
    )
    outs = [em.argument("field", f) for f, _ in gp.fields]
    results = [f"res{i}" for i in range(len(outs))]
    src = (
        GATHER_PASS.replace("{CELL_LOOP}", CELL_LOOP)
        .replace("{A_LOADS}", A_LOADS)
        .replace("{NAME}", gp.name)
        .replace("{DOC}", f"{gp.owner.__qualname__}: {gp.name}")
        .replace("{ZERO}", "".join(f"                {o}[ia] = 0.0\n" for o in outs))
        .replace("{INITS}", zeroed(sums))
        .replace("{TERMS}", body)
        .replace("{RESULTS}", ", ".join(results))
        .replace("{FINISH}", finish)
        .replace("{ARGS}", args)
        .replace("{STORE}", "".join(f"            {o}[ia] = {r}\n" for o, r in zip(outs, results)))
        .replace("{EXTRA}", em.signature())
    )
    return src, em.imports, em.deps, em.extra


DENSITY_PASS = '''
@njit(parallel=True, cache=True)
def {NAME}(cell_start, corder, ncx, ncy, per_x, per_y, lx, ly, rc2, h, hh, hc, gp, x, rho, m, kind, in_sums, out):
    """{DOC}: for each fluid particle a, its sums over itself and its fluid and in-sum wall neighbours, then
    the finish; wall particles keep their {FIELD}."""
{CELL_LOOP}            if kind[ia] != 0:
                out[ia] = {FIELD}[ia]
                continue
            xa = x[ia, 0]
            ya = x[ia, 1]
            w0 = kernel_W(0.0, {HA})
{INITS}{SELF}{NEIGHBOURS}{SKIP}{W}{TERMS}            out[ia] = {FINISH}({ARGS})
'''
#: the test of a wall neighbour that is not in the sums; written only where some wall model is not (the
#: indirect load and branch cost 45 % of the summation pass, measured on the cavity)
SUM_SKIP = """\
                        kb = kind[ib]
                        if kb != 0 and in_sums[kb] == 0:
                            continue
"""
#: a density pass's names: of a, of a itself as its own neighbour ("self"), of a neighbour b
DENSITY_A = {"m_a": "m[ia]", "rho_a": "rho[ia]", "vol_a": "(m[ia] / rho[ia])", "h": "{HA}"}
DENSITY_SELF = {
    **DENSITY_A,
    "m_b": "m[ia]",
    "rho_b": "rho[ia]",
    "vol_b": "(m[ia] / rho[ia])",
    "W": "w0",
    "r2": "0.0",
    "r": "0.0",
    "rx": "0.0",
    "ry": "0.0",
}
DENSITY_B = {
    **DENSITY_A,
    "m_b": "m[ib]",
    "rho_b": "rho[ib]",
    "vol_b": "(m[ib] / rho[ib])",
    "W": "w",
    "r2": "r2",
    "r": "math.sqrt(r2)",
    "rx": "rx",
    "ry": "ry",
    "h": "hp",
}


def density_pass_source(gp, *, skip: bool) -> tuple[str, list, list]:
    """(source; import lines; classes) of a density scheme's density pass ``gp`` (a :class:`GatherPass` of slot
    ``density``) named ``gp.name``: its terms on ``self`` give the sums' first values, those on ``fluid`` and
    ``pressure_wall`` the neighbours' (``skip``: some wall model is not in the sums, so the loop tests each wall
    neighbour); the finish's result replaces the pass's field."""
    gp.check()
    if gp.slot != "density" or [f for f, _ in gp.fields] != ["rho"]:
        raise ValueError(
            f"pass {gp.name} of {gp.owner.__qualname__}: a density pass has slot 'density' and the one "
            f"field 'rho' (it has slot {gp.slot!r}, fields {[f for f, _ in gp.fields]})"
        )
    em = Emitter(False, gp.name)
    field = "rho"
    sums = {s: f"s_{s}" for s in gp.sums}
    own = [t for t in ordered(gp.terms) if "self" in t.on]
    pairs = [t for t in ordered(gp.terms) if {"fluid", "pressure_wall"} & set(t.on)]
    for t in own + pairs:
        names = DENSITY_SELF if t in own else DENSITY_B
        missing = sorted(t.needs() - set(names))
        if missing:
            raise ValueError(f"pass {gp.name}: term {t.name} reads {missing}; a density pass has {sorted(names)}")
    for t in pairs:
        if not {"fluid", "pressure_wall"} <= set(t.on):
            raise ValueError(
                f"pass {gp.name}: term {t.name} acts on {sorted(t.on)}: a density pass's terms act on "
                "fluid and in-sum wall neighbours together"
            )
        t.check(sums=gp.sums)
    unknown = [n for n in gp.finish_reads() if n not in sums]
    if unknown:
        raise ValueError(f"pass {gp.name}: its finish reads {unknown}, not its sums {gp.sums}")
    reads_w = any("W" in t.needs() for t in pairs)
    src = (
        DENSITY_PASS.replace("{CELL_LOOP}", CELL_LOOP)
        .replace("{NAME}", gp.name)
        .replace("{FIELD}", field)
        .replace("{DOC}", f"{gp.owner.__qualname__}: {gp.name}")
        .replace("{INITS}", zeroed(sums))
        .replace("{SELF}", em.terms(own, dict(DENSITY_SELF), indent=" " * 12, sums=sums))
        .replace("{SKIP}", SUM_SKIP if skip else "")
        .replace("{W}", "                        w = kernel_W(math.sqrt(r2), hp)\n" if reads_w else "")
        .replace("{TERMS}", em.terms(pairs, dict(DENSITY_B), indent=" " * 24, sums=sums))
        .replace("{FINISH}", em.finish(gp))
        .replace("{ARGS}", ", ".join(sums[n] for n in gp.finish_reads()))
    )
    return src, em.imports, em.deps


WALL_STATE = '''
@njit(parallel=True, cache=True)
def wall_extrapolate(cell_start, corder, ncx, ncy, per_x, per_y, lx, ly, rc2, h, hh, hc, gp, x, v, rho, p, e, kind, mat, setx, set_prm, extrap,
                     eos_prm, bf_prm, vt, aw, acc, ac):
    """The state passes of the extrapolating wall models ({MODELS}): for each of their wall particles a, its sums
    over its fluid neighbours, then its model's finish: p_w (clamped at the reference pressure where the set's
    row begins with a clamp flag), rho_w = rho(p_w) and the velocity vt it shows viscous terms."""
{CELL_LOOP}            ka = kind[ia]
            if extrap[ka] == 0:
                continue
            xa = x[ia, 0]
            ya = x[ia, 1]
{GRAVITY}{INITS}{NEIGHBOURS}                        if kind[ib] != 0:
                            continue
                        w = kernel_W(math.sqrt(r2), hp)
{TERMS}{FINISHES}            if ok:
{ENERGY}                if set_prm[setx[ia]][0] > 0.5:  # clamp: no suction below the reference pressure
                    pw = max(pw, eos_pressure(eos_prm[mat[ia]][0], {EA}, eos_prm[mat[ia]]))
                p[ia] = pw
                rho[ia] = eos_density(pw, {EA}, eos_prm[mat[ia]])
            vt[ia, 0] = vtx
            vt[ia, 1] = vty
'''
#: a walls pass's names: of the wall particle a, and of its fluid neighbour b
WALL_A = {
    "vx_a": "v[ia, 0]",
    "vy_a": "v[ia, 1]",
    "gx_a": "gx",
    "gy_a": "gy",
    "awx_a": "aw[ia, 0]",
    "awy_a": "aw[ia, 1]",
    "pvac_a": "eos_pressure(0.0, {EA}, eos_prm[mat[ia]])",  # the fluid's pressure at zero density
    "prm": "set_prm[setx[ia]]",
}
WALL_B = {
    "W": "w",
    "p_b": "p[ib]",
    "rho_b": "rho[ib]",
    "rx": "rx",
    "ry": "ry",
    "r2": "r2",
    "h": "hp",
    "vx_b": "v[ib, 0]",
    "vy_b": "v[ib, 1]",
    "m_b": "m[ib]",
    "ax_b": "(acc[ib, 0] + ac[ib, 0])",
    "ay_b": "(acc[ib, 1] + ac[ib, 1])",
}


def wall_state_source(models, *, gravity: str, energy: bool) -> tuple[str, list, list]:
    """(source of ``wall_extrapolate``; import lines; classes) from the state passes (slot ``walls``) of the
    extrapolating wall ``models``, ``[(kind, model), ...]``: one neighbour loop with every sum they declare
    (each once, in their order), then each kind's finish; ``gravity``: the lines that set gx, gy at a."""
    em = Emitter(energy, "walls")
    passes = []
    for k, m in models:
        own = list(m.passes())
        if len(own) != 1 or own[0].slot != "walls":
            raise ValueError(
                f"wall model {m.name!r} extrapolates but declares {len(own)} pass(es) "
                f"{[(gp.name, gp.slot) for gp in own]}: an extrapolating wall model declares exactly one "
                "GatherPass of slot 'walls' (its sums and the finish that gives p_w and the velocity shown)"
            )
        own[0].check()
        passes.append((k, m, own[0]))
    terms, sums = {}, {}
    for _, m, gp in passes:
        for t in gp.terms:
            t.check(sums=gp.sums)
            missing = sorted(t.needs() - set(WALL_B) - {"e_b"})
            if missing:
                raise ValueError(
                    f"wall model {m.name!r}: term {t.name} reads {missing}; a walls pass has "
                    f"{sorted(set(WALL_B) | {'e_b'})}"
                )
            if terms.setdefault(t.name, t) != t:
                raise ValueError(f"wall model {m.name!r}: its term {t.name} differs from another model's of that name")
        for n in gp.sums:
            sums.setdefault(n, f"s_{n}")
    names = {**WALL_B, "e_b": "e[ib]" if energy else "0.0"}
    body = em.terms(ordered(list(terms.values())), names, indent=" " * 24, sums=sums)
    finishes, energy_lines = [], []
    for i, (k, m, gp) in enumerate(passes):
        args = []
        for n in gp.finish_reads():
            if n not in sums and n not in WALL_A:
                raise ValueError(
                    f"wall model {m.name}: its state finish reads {n!r}: neither its sums {gp.sums} "
                    f"nor one of {sorted(WALL_A)}"
                )
            args.append(sums.get(n) or WALL_A[n])
        call = f"ok, pw, vtx, vty, ew = {em.finish(gp)}({', '.join(args)})\n"
        if len(passes) == 1:
            finishes.append("            " + call)
        else:
            head = "if" if i == 0 else "elif" if i < len(passes) - 1 else "else"
            finishes.append(f"            {head}{f' ka == {k}' if head != 'else' else ''}:\n                {call}")
        if energy and any(f == "e" for f, _ in gp.fields):
            energy_lines.append(f"                if ka == {k}:\n                    e[ia] = ew\n")
    src = (
        WALL_STATE.replace("{CELL_LOOP}", CELL_LOOP)
        .replace("{GRAVITY}", gravity)
        .replace("{MODELS}", ", ".join(m.name for _, m, _ in passes))
        .replace("{INITS}", zeroed(sums))
        .replace("{TERMS}", body)
        .replace("{FINISHES}", "".join(finishes))
        .replace("{ENERGY}", "".join(energy_lines))
    )
    return src, em.imports, em.deps
