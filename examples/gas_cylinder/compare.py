"""The paper's supersonic gas cylinder: drag coefficient of a disc driven at 729.7 m/s through air.

    quanta run examples/gas_cylinder/scene.toml -o gas_cylinder.h5       # dx = 4 mm, 28 125 particles
    python examples/gas_cylinder/compare.py gas_cylinder.h5              # C_d, plot gas_cylinder.png
    python examples/gas_cylinder/compare.py --resolutions                # both laws at dx = 16, 8, 4 mm, run times
    python examples/gas_cylinder/compare.py --resolutions --long         # ... in a 2.0 x 1.0 m chamber
    python examples/gas_cylinder/compare.py --body-frame [RUN.h5 ...]    # body_frame.toml: fixed disc, supersonic stream

scene.toml couples disc and gas by boundary particles carried in the disc (the accurate law),
momentum.toml by the paper's momentum law (eqs. 4-6).

C_d = F / (0.5 rho v^2 2R) per metre of thickness, from the run's history: the time integral
of the coupling force on the disc (``disc.coupling_impulse_x``, exact, where a sampled force is
not), differenced over a window.  In the paper's 0.9 m chamber the window is 1 to 2.5 diameters
of travel, the most there is before the far wall matters; but the bow shock of the impulsive
start is still moving out then (stand-off 0.7 R at 2 D, against the steady R of Billig's
correlation 0.386 R exp(4.67 / M^2)), and C_d(t) still falling.  ``--long`` runs a 2.0 x 1.0 m
chamber (the disc as far from the left wall, at mid-height): window 4.5 to 6.5 D, where the
stand-off is within about 15 % of the steady one, the shock still 0.35 m from the far wall, and
the bow shock's reflections off the side walls have not reached the wake (in a 2.0 x 0.5 m chamber
they fill it from about 4 D on: the base pressure rises to about p_inf and C_d drops by 0.2).  Each run's stand-off per frame
is printed.  The measured value at this Mach number
is uncertain: the reference file (Gowen & Perkins 1953, NACA TN 2960) verifies C_d = 2.1 near
M = 1 and 1.34 at M = 2.9; between them, the monotone trend gives about 1.35-1.45 at M = 2-2.5
(marked UNVERIFIED there).  We compare with 1.40 and show the band; the modified-Newtonian
forebody drag (no base drag, a lower bound) is printed beside it.
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SCENE = HERE / "scene.toml"
SCENES = {"boundary_particles": SCENE, "momentum": HERE / "momentum.toml"}
V, R, RHO, P, GAMMA = 729.7, 0.1, 1.2, 101325.0, 1.4
C = math.sqrt(GAMMA * P / RHO)
MACH = V / C
Q = 0.5 * RHO * V**2 * 2 * R           # N/m per unit C_d
D = 2 * R
WINDOW = (1.0 * D / V, 2.5 * D / V)     # s: 1 to 2.5 diameters of travel (the paper's 0.9 m chamber)
#: a larger chamber, 2.0 x 1.0 m, the disc starting as far from the left wall at mid-height: room for the bow
#: shock to form before the far wall matters, and its reflections off the side walls do not reach the wake
LONG = ["domain.box=[[-0.04, 2.04], [-0.04, 1.04]]", "fluid.air.fill.rectangle=[[0.0, 2.0], [0.0, 1.0]]",
        "wall.chamber.box.inner=[[0.0, 2.0], [0.0, 1.0]]", "solid.disc.genesis.box=[[0.05, 0.25], [0.4, 0.6]]",
        "solid.disc.group.0.region=[[0.0, 0.3], [0.0, 1.0]]", "run.end_time=1.85e-3",
        "run.output_times=[6.17e-4, 1.233e-3, 1.85e-3]"]          # frames at 2.25, 4.5 and 6.75 D of travel
LONG_WINDOW = (4.5 * D / V, 6.5 * D / V)   # s: the bow shock's stand-off within about 15 % of its steady value,
                                           # its front still 0.35 m (3 stand-offs) from the far wall
EXPECTED, BAND = 1.40, (1.35, 1.45)     # trend of Gowen & Perkins at M = 2-2.5 (unverified in the reference)


def newtonian(mach: float) -> float:
    """Modified-Newtonian forebody C_d at ``mach`` from the reference table (a lower bound)."""
    rows = [r for r in csv.DictReader(line for line in open(HERE / "cylinder_supersonic_drag.csv")
                                      if not line.startswith("#")) if "Newtonian" in r["source"]]
    m = np.array([float(r["Mach"]) for r in rows])
    cd = np.array([float(r["Cd"]) for r in rows])
    return float(np.interp(mach, m, cd))


def window(run):
    """The averaging window (s) of a run: the long chamber's if its gas reaches beyond 1.5 m."""
    return LONG_WINDOW if float(run.frame(0)["air"]["x"][:, 0].max()) > 1.5 else WINDOW


def drag(run_file):
    """(times, C_d(t) over successive history intervals, C_d over the run's window)."""
    import quanta

    run = quanta.load(run_file)
    w = window(run)
    t, j = np.asarray(run.history["time"]), np.asarray(run.history["disc.coupling_impulse_x"])
    cd_t = -np.diff(j) / np.diff(t) / Q
    if t[-1] < w[1]:
        return 0.5 * (t[1:] + t[:-1]), cd_t, float("nan")
    return 0.5 * (t[1:] + t[:-1]), cd_t, -_impulse_cd(t, j, w)


def _impulse_cd(t, j, w):
    """C_d of the force along +x over the window w (s), from its exact impulse j(t) (N s/m)."""
    j0, j1 = np.interp(w, t, j)
    return float((j1 - j0) / (w[1] - w[0]) / Q)


def _stand_off(run_file, direction):
    """(t, bow-shock stand-off / R) at each frame after t = 0: the shock is the gas particle farthest from the
    disc on the side the gas comes from (``direction`` +1: ahead of a disc moving along +x; -1: upstream of a
    fixed disc in a stream along +x), within dx of its axis, at more than twice the ambient density."""
    import quanta

    run = quanta.load(run_file)
    dx = float(np.sqrt(run.frame(0)["air"]["m"][0] / RHO))
    rows = []
    for i in range(1, len(run)):
        fr = run.frame(i)
        c = fr["disc"]["x"][0]
        x, rho = fr["air"]["x"], fr["air"]["rho"]
        ahead = (np.abs(x[:, 1] - c[1]) < dx) & (direction * (x[:, 0] - c[0]) > 0) & (rho > 2.0 * RHO)
        if ahead.any():
            rows.append((run.times[i], (float(np.max(direction * (x[ahead, 0] - c[0]))) - R) / R))
    return rows


def stand_off(run_file):
    """(travel in diameters, bow-shock stand-off / R) at each frame after t = 0 of the moving disc."""
    return [(V * t / D, s) for t, s in _stand_off(run_file, +1)]


def billig(mach: float) -> float:
    """Billig's (1967) correlation for the steady bow-shock stand-off of a cylinder, over R."""
    return 0.386 * math.exp(4.67 / mach**2)


def errors(run_file) -> dict:
    _, _, cd = drag(run_file)
    return {"cd": cd, "error": cd / EXPECTED - 1.0}


def energy_balance(run_file):
    """(time, gas energy gained (J/m), work done on the gas by the disc (J/m)) at each frame after t = 0:
    sum m (e + v^2 / 2) of the gas against V times the impulse the gas gave the disc."""
    import quanta

    run = quanta.load(run_file)
    h = run.history
    t, j = np.asarray(h["time"]), np.asarray(h["disc.coupling_impulse_x"])
    rows, e0 = [], None
    for i in range(len(run)):
        air = run.frame(i)["air"]
        e = float(np.sum(air["m"] * (air["e"] + 0.5 * np.sum(air["v"] ** 2, axis=1))))
        if e0 is None:
            e0 = e
            continue
        rows.append((run.times[i], e - e0, -V * float(np.interp(run.times[i], t, j))))
    return rows


def report(run_file) -> bool:
    import quanta

    _, cd_t, cd = drag(run_file)
    w = window(quanta.load(run_file))
    print(f"{run_file}: Mach {MACH:.3f} (c = {C:.1f} m/s); window {w[0] * 1e3:.3f}-{w[1] * 1e3:.3f} ms "
          f"({w[0] * V / D:g} to {w[1] * V / D:g} diameters of travel)")
    if not math.isfinite(cd):
        print("  the run ends before the window: no C_d")
        return False
    print(f"  C_d = {cd:.3f} over the window; measured trend {EXPECTED:.2f} ({BAND[0]:.2f}-{BAND[1]:.2f}): "
          f"{cd / EXPECTED - 1:+.1%}; modified-Newtonian forebody (lower bound) {newtonian(MACH):.3f}")
    for travel, s in stand_off(run_file):
        print(f"  after {travel:.2f} D of travel: bow-shock stand-off {s:.3f} R (steady, Billig 1967: "
              f"{billig(MACH):.3f} R)")
    for t, gain, work in energy_balance(run_file):
        print(f"  t = {t * 1e3:.3f} ms: gas energy gained {gain:.4g} J/m, work of the disc on it {work:.4g} J/m "
              f"({gain / work - 1:+.2%})")
    return True


def plot(run_files, out_png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import quanta

    first = quanta.load(run_files[0])
    frames = [i for i in range(len(first)) if first.times[i] > 0][:3]
    fig, axes = plt.subplots(1 + len(frames), 1, figsize=(8, 3.2 * (1 + len(frames))))
    ax = axes[0]
    for f in run_files:
        tm, cd_t, cd = drag(f)
        k = max(1, len(cd_t) // 40)  # impulse differenced over about 40 intervals
        run = quanta.load(f)
        law = "momentum law" if "momentum" in str(f) else "boundary particles"
        label = f"{law}, {run.frame(0)['air']['x'].shape[0]} SPH particles: C_d = {cd:.2f} in the window"
        n = (len(cd_t) // k) * k
        ax.plot(tm[:n].reshape(-1, k).mean(axis=1) * 1e3, cd_t[:n].reshape(-1, k).mean(axis=1), label=label)
    w = window(first)
    ax.axvspan(w[0] * 1e3, w[1] * 1e3, color="0.9", label=f"window: {w[0] * V / D:g}-{w[1] * V / D:g} D of travel")
    ax.axhspan(*BAND, color="tab:green", alpha=0.2, label=f"measured trend at M = 2-2.5 ({BAND[0]}-{BAND[1]})")
    ax.axhline(newtonian(MACH), color="tab:gray", ls="--", label="modified Newtonian forebody (lower bound)")
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("C_d")
    ax.set_ylim(0, 4)
    ax.legend(fontsize=7)
    ax.set_title(f"disc R = {R} m at {V} m/s (Mach {MACH:.2f}) in air")
    for a, i in zip(axes[1:], frames):
        fr = first.frame(i)
        air, disc = fr["air"], fr["disc"]
        sc = a.scatter(air["x"][:, 0], air["x"][:, 1], c=air["rho"], s=1, cmap="viridis", vmin=0, vmax=4 * RHO)
        for x, r in zip(disc["x"], disc["r"]):
            a.add_patch(plt.Circle(x, r, color="k", fill=False))
        a.set_aspect("equal")
        a.set_title(f"t = {first.times[i] * 1e3:.3f} ms: density (kg/m^3)", fontsize=9)
        fig.colorbar(sc, ax=a, fraction=0.03)
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)
    plt.close(fig)
    return out_png


def resolutions(outdir: Path, spacings=(16.0e-3, 8.0e-3, 4.0e-3), long=False):
    from quanta.workflows.study import Case, run_study

    done = []
    extra = LONG if long else []
    for law, scene in SCENES.items():
        cases = [Case(f"{law}-dx={dx * 1e3:g}mm", [f"fluid.air.fill.spacing={dx}"] + extra, {"dx": dx, "law": law})
                 for dx in spacings]
        done += run_study(scene, cases, outdir / law, errors=errors)  # a folder per law: run_study numbers from 0
    print()
    w = LONG_WINDOW if long else WINDOW
    print(f"{'2.0 x 1.0' if long else '0.9 x 0.5'} m chamber, window {w[0] * V / D:g}-{w[1] * V / D:g} D of travel")
    print(f"{'law':>18} {'dx (mm)':>8} {'particles':>9} {'steps':>6} {'wall (s)':>9} {'C_d':>7} {'vs 1.40':>8}")
    for o in done:
        head = f"{o.case.meta['law']:>18} {o.case.meta['dx'] * 1e3:8.3g} {o.particles:9d} {o.steps:6d} {o.wall:9.1f}"
        if not o.stable:
            print(f"{head}  {o.message}")
            continue
        print(f"{head} {o.errors['cd']:7.3f} {o.errors['error']:+8.1%}")
    finest = {}
    for o in done:
        if o.stable:
            finest[o.case.meta["law"]] = o.path
    if finest:
        print(f"wrote {plot(list(finest.values()), outdir / 'gas_cylinder.png')}")
    return done


BODY_FRAME = HERE / "body_frame.toml"
BODY_WINDOW = (2.0e-3, 3.5e-3)   # s: 7.3 to 12.8 D/U after the impulsive start (C_d steady to 1 % from about 6 D/U)


def body_frame_drag(run_file):
    """C_d over BODY_WINDOW from the exact impulse of the coupling force (drag along +x)."""
    import quanta

    run = quanta.load(run_file)
    t, j = np.asarray(run.history["time"]), np.asarray(run.history["disc.coupling_impulse_x"])
    return _impulse_cd(t, j, BODY_WINDOW)


def body_frame_stand_off(run_file):
    """(t, stand-off / R) per frame of the fixed disc (body_frame.toml)."""
    return _stand_off(run_file, -1)


def body_frame(run_files, outdir: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import quanta

    if not run_files:
        from quanta.workflows.study import Case, run_study

        cases = [Case(f"dx={dx * 1e3:g}mm", [f"fluid.air.fill.spacing={dx}"], {"dx": dx}) for dx in (16e-3, 8e-3)]
        done = run_study(BODY_FRAME, cases, outdir / "body_frame")
        run_files = [o.path for o in done if o.stable]
        for o in done:
            print(f"  {o.case.label}: {o.particles} particles, {o.steps} steps, {o.wall:.1f} s")
    print(f"body frame: Mach {MACH:.3f}; C_d over {BODY_WINDOW[0] * 1e3:g}-{BODY_WINDOW[1] * 1e3:g} ms "
          f"({BODY_WINDOW[0] * V / D:.1f}-{BODY_WINDOW[1] * V / D:.1f} D/U); Billig's steady stand-off {billig(MACH):.3f} R")
    for f in run_files:
        cd = body_frame_drag(f)
        so = body_frame_stand_off(f)
        late = [s for t, s in so if t >= BODY_WINDOW[0]]
        print(f"  {f}: C_d {cd:.3f} ({cd / EXPECTED - 1:+.1%} from {EXPECTED}; band {BAND[0]}-{BAND[1]}), stand-off "
              f"{np.mean(late):.3f} R ({np.mean(late) / billig(MACH) - 1:+.1%} from Billig; {min(late):.3f}-{max(late):.3f} "
              "over the window's frames)")
    run = quanta.load(run_files[-1])
    fr = run.frame(-1)
    air, disc = fr["air"], fr["disc"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 9))
    sc = axes[0].scatter(air["x"][:, 0], air["x"][:, 1], c=air["rho"], s=1, cmap="viridis", vmin=0, vmax=5 * RHO)
    for x, r in zip(disc["x"], disc["r"]):
        axes[0].add_patch(plt.Circle(x, r, color="k", fill=False))
    axes[0].set_aspect("equal")
    axes[0].set_title(f"t = {run.times[-1] * 1e3:.2f} ms: density (kg/m^3), fixed disc in a Mach {MACH:.2f} stream")
    fig.colorbar(sc, ax=axes[0], fraction=0.03)
    for f in run_files:
        r = quanta.load(f)
        t, j = np.asarray(r.history["time"]), np.asarray(r.history["disc.coupling_impulse_x"])
        k = max(1, len(t) // 60)
        tt, jj = t[::k], j[::k]
        axes[1].plot(0.5 * (tt[1:] + tt[:-1]) * 1e3, np.diff(jj) / np.diff(tt) / Q, label=f"{Path(f).name}: C_d {body_frame_drag(f):.3f}")
    axes[1].axvspan(BODY_WINDOW[0] * 1e3, BODY_WINDOW[1] * 1e3, color="0.9", label="window")
    axes[1].axhspan(*BAND, color="tab:green", alpha=0.2, label="measured trend at M = 2-2.5")
    axes[1].set_xlabel("t (ms)")
    axes[1].set_ylabel("C_d")
    axes[1].set_ylim(0, 3)
    axes[1].legend(fontsize=7)
    png = outdir / "body_frame.png"
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="*", help="run files of examples/gas_cylinder/scene.toml (the first is pictured)")
    ap.add_argument("-o", "--output", help="PNG to write (default: next to the first run file)")
    ap.add_argument("--resolutions", action="store_true", help="both laws at dx = 16, 8 and 4 mm; C_d and run times")
    ap.add_argument("--long", action="store_true", help="with --resolutions: a 2.0 x 1.0 m chamber "
                                                        "(window 4.5-6.5 D of travel)")
    ap.add_argument("--spacings", default="16,8,4", help="with --resolutions: spacings in mm (default 16,8,4)")
    ap.add_argument("--outdir", default="gas_cylinder_runs", help="where --resolutions puts its runs")
    ap.add_argument("--body-frame", action="store_true", help="body_frame.toml runs (given, or at 16 and 8 mm)")
    args = ap.parse_args(argv)
    if args.body_frame:
        out = Path(args.outdir)
        out.mkdir(parents=True, exist_ok=True)
        body_frame(args.runs, out)
        return 0
    if args.resolutions:
        spacings = tuple(float(v) * 1e-3 for v in args.spacings.split(","))
        done = resolutions(Path(args.outdir), spacings, long=args.long)
        return 0 if all(o.stable for o in done) else 1
    if not args.runs:
        ap.error("give run files, or --resolutions")
    ok = all([report(f) for f in args.runs])
    png = args.output or str(Path(args.runs[0]).with_suffix(".png"))
    print(f"wrote {plot(args.runs, png)}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
