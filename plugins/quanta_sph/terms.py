"""SPH pair terms as declarations: what a term reads, what it adds to, between which particles it acts.

A component that contributes to a gather pass lists its terms in ``pair_terms()``; the loop generator
(:mod:`quanta_sph.passes`) fuses the terms of the components a scene names into one loop per pass and calls
each term's ``@njit`` pair function with the quantities its parameters name. Nothing else in the loop
knows what the term computes.

A pair function's parameters are names from :data:`PAIR_NAMES` (and ``prm``, the term's parameter row).
It returns one value per name in ``adds`` (added, in order, to the pass's sums of particle a), then one per
name in ``gives`` (pair values that later terms of the same pair may read by that name: the pressure term
gives ``fp``, the coefficient of x_ab in its acceleration, which the energy equation's work term reads).
The sums of a particle are added to in the order of the terms (the order of the slots in
:data:`ORDER`, a third party's terms after them), so a term's place in the order fixes the round-off.
"""

from __future__ import annotations

import inspect
import re
from dataclasses import dataclass, field

import numpy as np

from quanta.component import Component

#: the quantities a pair function may take, by name (a: the particle the pass gathers for, b: its neighbour)
PAIR_NAMES = {
    "rx": "x_a - x_b, x component (m)",
    "ry": "x_a - x_b, y component (m)",
    "r2": "|x_ab|^2 (m^2)",
    "r": "|x_ab| (m)",
    "h": "the pair's smoothing length (m)",
    "F": "(1/r) dW/dr of the pair (1/m^4)",
    "W": "W(r, h) of the pair (1/m^2)",
    "m_a": "mass of a (kg/m)",
    "m_b": "mass of b as a sees it (kg/m)",
    "rho_a": "density of a (kg/m^3)",
    "rho_b": "density of b as a sees it (kg/m^3; a wall of another fluid: its density from a's EOS)",
    "p_a": "pressure of a (Pa)",
    "p_b": "pressure of b (Pa)",
    "e_a": "specific internal energy of a (J/kg)",
    "e_b": "that of b (J/kg)",
    "cs_a": "sound speed of a (m/s)",
    "cs_b": "sound speed of b (m/s; a wall: a's)",
    "mu_a": "dynamic viscosity of a's fluid (Pa s)",
    "mu_b": "that of b's (a wall: a's)",
    "divv_a": "velocity divergence of a at the previous evaluation (1/s)",
    "divv_b": "that of b",
    "vx": "v_a - v_b, x (m/s)",
    "vy": "v_a - v_b, y (m/s)",
    "vsx": "v_a minus the velocity b shows viscous terms, x (m/s; a wall: its no-slip or free-slip velocity)",
    "vsy": "the same, y (m/s)",
    "vr": "v_ab . x_ab (m^2/s)",
    "vx_b": "velocity of b, x (m/s)",
    "vy_b": "velocity of b, y (m/s)",
    "ax_b": "acceleration of b at the last evaluation, x (m/s^2; the walls pass's fluid neighbour only)",
    "ay_b": "the same, y (m/s^2)",
    "mat_a": "index of a's fluid (0, 1, ... in the order of the [[fluid]] tables)",
    "mat_b": "that of b (a wall: its fluid's)",
    "vol_a": "m_a / rho_a, the area of a (m^2 per m)",
    "vol_b": "m_b / rho_b, the area of b (m^2 per m)",
    "rho0_a": "reference density of a's fluid (kg/m^3)",
    "c0_a": "reference sound speed of a's fluid (m/s)",
    "drho_hydro": "the hydrostatic density step from a to b, (rho_a / c_a^2) (g . x_ba), c_a the sound speed of "
    "a's EOS at rho_a (kg/m^3; 0 without a body force)",
}

#: the sums a pass adds to, by name, and what each becomes
SUMS = {
    "acc.x": "acceleration of a, x (m/s^2)",
    "acc.y": "acceleration of a, y (m/s^2)",
    "de": "d(e_a)/dt (W/kg)",
    "divv": "-rho_a div v_a (kg/m^3/s), stored as div v_a",
    "xsph.x": "XSPH velocity correction of a, x (m/s)",
    "xsph.y": "the same, y (m/s)",
    "shift.x": "concentration gradient of a, x (1/m), turned into a shift",
    "shift.y": "the same, y (1/m)",
    "drho": "d(rho_a)/dt (kg/m^3/s)",
    "rho": "summation density of a (kg/m^3; a density pass)",
    "nrm": "sum_b V_b W_ab at a, the kernel's partition of unity (-; a density pass)",
}

#: neighbour classes a term may act on: fluid particles; fluid particles of a's own fluid (a itself fluid);
#: wall particles that take part in the pressure sums (their density evolves or is extrapolated); every fixed
#: wall particle; boundary particles carried by another phase's body (their pair accelerations kept apart, the
#: reaction gathered from the same terms); a itself ("self": b = a at r = 0, a sum's own contribution, added
#: first; in a density pass). The density-rate pass also gathers for evolving wall particles a, from their fluid
#: neighbours ("fluid").
NEIGHBOURS = ("fluid", "same_fluid", "pressure_wall", "wall", "carried", "self")


@dataclass(frozen=True)
class PairTerm:
    """One term of a gather pass.

    ``owner.attr`` is the ``@njit`` pair function (the generated module imports it from the owner's module and
    inlines it, with every ``@njit`` function it calls); None: the term is its ``adds`` expressions alone.
    ``returns`` names the function's results: later terms of the same pair may read them by these names.
    ``adds`` pairs each sum it adds to (:data:`SUMS`) with an expression of those names and of
    :data:`PAIR_NAMES` (``("acc.x", "fp * rx")``). ``on``: the neighbour classes it acts on
    (:data:`NEIGHBOURS`). ``prm``: the name of its parameter row among the pass's arguments (None: it reads
    none). ``order``: where it comes among the pass's terms (a sum is added to in this order, which fixes the
    round-off; the built-in terms are at 10-80, a third party's default 100). ``passname``: "rates" (the
    accelerations and the rates computed with them) or "density_rate" (d(rho)/dt, before the EOS)."""

    name: str
    owner: type | None
    attr: str | None
    returns: tuple[str, ...] = ()
    adds: tuple[tuple[str, str], ...] = ()
    on: frozenset = field(default_factory=lambda: frozenset({"fluid"}))
    prm: str | None = None
    order: float = 100.0
    passname: str = "rates"
    #: left out of the loop (not an error) when a name it reads is returned by no term of the scene
    optional: bool = False

    @property
    def function(self):
        return getattr(self.owner, self.attr) if self.attr is not None else None

    def reads(self) -> tuple[str, ...]:
        """The names of the pair function's parameters (what it reads), ``prm`` included."""
        f = self.function
        if f is None:
            return ()
        return tuple(inspect.signature(getattr(f, "py_func", f)).parameters)

    def needs(self) -> set[str]:
        """Every name the term reads: its function's parameters (less ``prm``) and its expressions' names."""
        return {n for n in self.reads() if n != "prm"} | {n for _, e in self.adds for n in names_in(e)}

    def check(self, given=(), sums=None) -> None:
        """Raise ValueError, naming the term, if it reads a name the loop does not have (``given``: what the
        terms before it return, and the fields gather passes declared), adds to none of ``sums`` (default
        :data:`SUMS`), or its parameter row and function disagree."""
        sums = SUMS if sums is None else sums
        known = set(PAIR_NAMES) | set(given) | set(self.returns)
        unknown = sorted(n for n in self.needs() if n not in known)
        if unknown:
            raise ValueError(
                f"pair term {self.name}: its function reads {unknown}, which the loop does not have "
                f"(known: {', '.join(sorted(PAIR_NAMES))}, prm, and what earlier terms return: "
                f"{', '.join(sorted(given)) or 'nothing'})"
            )
        bad = [s for s, _ in self.adds if s not in sums]
        if bad:
            raise ValueError(f"pair term {self.name}: adds to {bad}, not a sum of its pass (known: {', '.join(sums)})")
        if self.function is not None and ("prm" in self.reads()) != (self.prm is not None):
            raise ValueError(
                f"pair term {self.name}: its function {'reads' if self.prm is None else 'lacks'} prm "
                f"but the declaration {'gives no' if self.prm is None else 'gives a'} parameter row"
            )
        if not self.on or not set(self.on) <= set(NEIGHBOURS):
            raise ValueError(f"pair term {self.name}: acts on {sorted(self.on)}; choose among {NEIGHBOURS}")
        if "self" in self.on and self.passname != "density_sum":
            raise ValueError(
                f"pair term {self.name}: acts on 'self', which only a density pass's terms may (passname 'density_sum')"
            )


#: the velocity divergence of a, over its fluid neighbours: the next evaluation's ``divv_a`` (stored by the rates
#: loop; wall particles 0). Declared by every component that reads ``divv_a`` (the heat models, a switched
#: artificial viscosity); one term in the loop however many declare it
DIVERGENCE = PairTerm("divergence", None, None, adds=(("divv", "m_b * (vx * rx + vy * ry) * F"),), order=30)


_NAME = re.compile(r"(?<![.\w])[A-Za-z_]\w*")


def names_in(expr: str) -> set[str]:
    """The identifiers of an expression (not attributes, not the exponent of a number such as 1e-9)."""
    return {m.group(0) for m in _NAME.finditer(expr)}


def substitute(expr: str, names: dict) -> str:
    """``expr`` with each identifier in ``names`` replaced by its loop expression."""
    return _NAME.sub(lambda m: str(names[m.group(0)]) if m.group(0) in names else m.group(0), expr)


def ordered(terms) -> list[PairTerm]:
    """``terms`` in the order they add to the sums (their ``order``, then the order given)."""
    return [t for _, _, t in sorted((t.order, i, t) for i, t in enumerate(terms))]


@dataclass(frozen=True)
class GatherPass:
    """A pass of a component's own, run after the EOS and before the accelerations: for each fluid particle a,
    sums over its fluid neighbours (``terms``, whose ``adds`` name the pass's ``sums``), then ``owner.finish``
    (an ``@njit`` function of the sums by name, of a's own quantities by their pair names, and of ``prm``, the
    component's parameter row) whose results are stored, one per name, in ``fields``: new per-particle fields (allocated only
    when a scene names the component) that the terms of later passes read as ``<field>_a`` and ``<field>_b``.
    Wall particles get 0 in these fields. ``fields`` pairs each name with its description and unit.

    ``slot = "density"``: a density pass instead (a density scheme's: summation, the Shepard filter), run in the
    density slot before the EOS: its one field is an existing one (``rho``) that the finish's result replaces
    (through a spare array: the pass reads the old values throughout; wall particles keep theirs), and its terms
    act on ``self``, ``fluid`` and ``pressure_wall`` neighbours (the in-sum walls).

    ``slot = "walls"``: an extrapolating wall model's state pass, after the EOS: for each of its wall particles
    a, sums over a's fluid neighbours, then the finish, which returns ``(ok, p_w, vt_x, vt_y, e_w)``: where
    ``ok``, the pressure p_w (kept at or above the reference pressure where the wall set's parameter row begins
    with a clamp flag > 0.5) and the density rho(p_w); always the velocity the wall shows viscous terms; with a
    field ``e`` in ``fields`` and an energy equation, the energy e_w (set before the EOS is applied). The finish
    reads its sums and ``vx_a``, ``vy_a``, ``gx_a``, ``gy_a`` (the body force at a), ``awx_a``, ``awy_a`` (a's
    acceleration, carried boundary particles), ``pvac_a`` (the EOS's pressure at zero density, a's fluid) and
    ``prm`` (the wall set's row)."""

    name: str
    owner: type
    finish: str
    sums: tuple[str, ...]
    terms: tuple[PairTerm, ...]
    fields: tuple[tuple[str, str], ...]
    slot: str = "rates"

    def finish_reads(self) -> tuple[str, ...]:
        f = getattr(self.owner, self.finish)
        return tuple(inspect.signature(getattr(f, "py_func", f)).parameters)

    def check(self) -> None:
        """Raise ValueError if a field's name is taken (its terms and finish are checked as the pass is written)."""
        if self.slot not in ("rates", "density", "walls"):
            raise ValueError(f"pass {self.name}: slot {self.slot!r}; choose rates, density or walls")
        if self.slot != "rates":
            return
        clash = [f for f, _ in self.fields if f in PAIR_NAMES or not f.isidentifier()]
        if clash:
            raise ValueError(f"pass {self.name}: field names {clash} are taken or not identifiers")


class TermComponent(Component):
    """The base of a component that adds pair terms (and passes of its own) to the SPH loops from a slot the SPH
    plugin does not know: its ``role`` is the ``[sph]`` key a scene names it under (``[sph] surface_tension =
    {name = "...", ...}``). ``pair_terms()`` and ``passes()`` return its declarations; a term or pass whose
    parameter row is ``"own"`` gets ``prm()``."""

    def pair_terms(self) -> list[PairTerm]:
        return []

    def passes(self) -> list[GatherPass]:
        return []

    def prm(self):
        return np.zeros(1)


def term_roles(registry, known=()) -> list[str]:
    """The roles of installed :class:`TermComponent` classes other than ``known`` (the plugin's own slots): the
    extra ``[sph]`` keys a scene may name."""
    return sorted(
        {
            e.component.role
            for e in registry.entries()
            if e.component.role not in known and issubclass(e.component, TermComponent)
        }
    )


DOCS_BEGIN = "<!-- pair terms: from the declaration (python -m quanta_sph.terms docs/components rewrites this) -->"
DOCS_END = "<!-- end of pair terms -->"


def describe(component) -> str:
    """The docs block of a component's pair terms and passes, from its declarations: what each reads, returns
    and adds to, and where it acts ('' for a component without any)."""
    terms = list(getattr(component, "pair_terms", list)())
    passes = list(getattr(component, "passes", list)())
    if not terms and not passes:
        return ""
    rows = ["| term | pass | acts on | reads | returns | adds |", "|---|---|---|---|---|---|"]

    def row(t, passname):
        reads = sorted(t.needs() - set(t.returns))
        adds = "; ".join(f"{s} += {e}" for s, e in t.adds)
        rows.append(
            f"| `{t.name}` | {passname} | {', '.join(sorted(t.on))} | {', '.join(reads) or '-'}"
            f"{' + prm' if t.prm else ''} | {', '.join(t.returns) or '-'} | `{adds}` |"
        )

    for t in terms:
        row(t, "accelerations" if t.passname == "rates" else t.passname.replace("_", " "))
    for gp in passes:
        for t in gp.terms:
            row(t, f"{gp.name} (its own)")
    head = (
        "Pair terms (order of the additions: " + ", ".join(f"`{t.name}` {t.order:g}" for t in terms) + "):"
        if terms
        else "Pair terms (of its passes):"
    )
    lines = [DOCS_BEGIN, "", head, ""] + rows
    for gp in passes:
        if gp.slot == "walls":
            lines += [
                "",
                f"Its pass `{gp.name}` (after the EOS, over its wall particles' fluid neighbours) sets the "
                "wall particles' p, rho and the velocity they show viscous terms"
                + (", and their energy," if gp.fields else "")
                + f" from `{gp.finish}`.",
            ]
            continue
        when = "in the density slot, before the EOS" if gp.slot == "density" else "before the accelerations"
        lines += [
            "",
            f"Its pass `{gp.name}` ({when}) stores "
            + ", ".join(f"`{f}` ({d})" for f, d in gp.fields)
            + f" from `{gp.finish}`.",
        ]
    return "\n".join(lines + ["", DOCS_END])


def rewrite_docs(folder) -> list[str]:
    """Put :func:`describe` of every registered component into its docs page ``<role>-<name>.md`` (replacing
    the block there, or appending it); returns the pages changed."""
    from pathlib import Path

    from quanta.registry import Registry

    changed = []
    for entry in Registry().entries():
        block = describe(entry.component.from_example(0))
        page = Path(folder) / f"{entry.role}-{entry.name}.md"
        if not block or not page.exists():
            continue
        text = page.read_text(encoding="utf-8")
        if DOCS_BEGIN in text:
            head, rest = text.split(DOCS_BEGIN, 1)
            new = head + block + rest.split(DOCS_END, 1)[1]
        else:
            new = text.rstrip("\n") + "\n\n" + block + "\n"
        if new != text:
            page.write_text(new, encoding="utf-8")
            changed.append(page.name)
    return changed


if __name__ == "__main__":
    import sys

    for name in rewrite_docs(sys.argv[1] if len(sys.argv) > 1 else "docs/components"):
        print("rewrote", name)
