"""Viscous flow past a fixed cylinder: drag coefficient and recirculation length against the literature.

    python examples/viscous_cylinder/compare.py RUN.h5 [RUN.h5 ...]   # C_d, L/D, picture per run
    python examples/viscous_cylinder/compare.py --resolutions --out DIR  # Re 20 and 40 at D/dx = 8, 12, 16
    python examples/viscous_cylinder/compare.py --domain --out DIR       # wider, longer upstream, at D/dx = 8
    python examples/viscous_cylinder/compare.py --paper --out DIR        # Re 30 in the paper's channel, both laws

C_d = F_x / (0.5 rho U^2 D): the mean of the history column ``cd`` (the coupling force on the disc)
over the last quarter of the run; L/D: where the time-averaged u on the wake's centre line (the
frames of the last quarter, particles within one spacing of it, bins of one spacing) turns positive,
from the cylinder's rear surface, over D.  References (cylinder_low_re_steady.csv): Dennis & Chang
1970 and Fornberg 1980, an unbounded stream; required C_d within 3 % and L/D within 5 % (issue 13).
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

import quanta

HERE = Path(__file__).resolve().parent
SCENE = HERE / "scene.toml"
PAPER = HERE / "re30_paper.toml"
U, D = 1.0, 0.1


def references() -> dict:
    """Re -> {source: (C_d, L/D)} of the numerical (and interpolated) rows of the reference file."""
    out = {}
    with open(HERE / "cylinder_low_re_steady.csv") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    for d in rows:
        if d["Cd"] and d["kind"].startswith(("numerical", "interpolation")):
            out.setdefault(int(d["Re"]), {})[d["source"].split(" 19")[0].split(" (")[0]] = (float(d["Cd"]), float(d["L_over_D"]))
    return out


def measure(path) -> dict:
    run = quanta.load(path)
    sc = run.scene()
    fl = sc["fluid"][0]
    dx = fl["fill"]["spacing"]
    re = round(U * D / fl["nu"])
    h = run.history
    t = h["time"]
    last = t >= 0.75 * t[-1]
    cd = h["cd"][last]
    (bx0, bx1), (cy0, cy1) = sc["solid"][0]["genesis"]["box"]
    xc, yc = 0.5 * (bx0 + bx1), 0.5 * (cy0 + cy1)
    R = sc["solid"][0]["genesis"]["radius"]
    edges = np.arange(xc + R, sc["domain"]["box"][0][1] - 0.1, dx)
    sums, counts = np.zeros(len(edges) - 1), np.zeros(len(edges) - 1)
    frames = [i for i in range(len(run)) if run.times[i] >= 0.75 * run.times[-1] - 1e-12]
    for i in frames:
        f = run.frame(i)[fl["name"]]
        w = (np.abs(f["x"][:, 1] - yc) < dx) & (f["x"][:, 0] > xc + R)
        k = np.digitize(f["x"][w, 0], edges) - 1
        ok = (k >= 0) & (k < len(counts))
        np.add.at(sums, k[ok], f["v"][w, 0][ok])
        np.add.at(counts, k[ok], 1)
    xb = 0.5 * (edges[1:] + edges[:-1])
    ub = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    L = 0.0
    neg = np.nonzero(ub < 0)[0]
    if neg.size:
        j = neg[-1] if np.all(ub[neg[0]:neg[-1] + 1] < 0) else neg[0] + np.argmax(ub[neg[0]:] >= 0) - 1
        j = min(j, len(ub) - 2)
        x0, x1, u0, u1 = xb[j], xb[j + 1], ub[j], ub[j + 1]
        L = (x0 - u0 * (x1 - x0) / (u1 - u0)) - (xc + R)
    # the fluid next to the surface in the last frame: how far its particles sit from the surface (over dx; < 0
    # inside the disc), and how fast they slide along it (u_t / U, over the upper and lower flanks, 45-135 deg)
    f = run.frame(-1)[fl["name"]]
    r = f["x"] - np.array([xc, yc])
    dist = np.hypot(r[:, 0], r[:, 1])
    near = dist < R + dx
    tangent = np.column_stack([-r[:, 1], r[:, 0]]) / np.maximum(dist, 1e-30)[:, None]
    ut = np.abs(np.sum(f["v"] * tangent, axis=1))
    flank = near & (np.abs(r[:, 1]) > np.abs(r[:, 0]))
    law = sc["coupling"][0]["name"]
    H = sc["domain"]["box"][1][1] - sc["domain"]["box"][1][0]
    return {"re": re, "dx": dx, "D/dx": D / dx, "cd": float(cd.mean()), "cd_std": float(cd.std()), "L/D": L / D,
            "law": law, "H/D": H / D, "time": float(t[-1]), "centre": (xc, yc), "R": R,
            "gap": float(((dist[near] - R) / dx).mean()) if near.any() else float("nan"),
            "inside": int((dist < R).sum()), "slip": float(ut[flank].mean() / U) if flank.any() else float("nan")}


def report(m, refs) -> str:
    ref = refs.get(m["re"], {})
    parts = [f"Re {m['re']}, D/dx {m['D/dx']:.0f}, H/D {m['H/D']:.1f}, law {m['law']}, t = {m['time']:g} s: "
             f"C_d {m['cd']:.3f} +- {m['cd_std']:.3f}, L/D {m['L/D']:.3f}; next to the surface: mean distance "
             f"{m['gap']:+.2f} dx, {m['inside']} particles inside the disc, slip u_t/U {m['slip']:.3f} on the flanks"]
    for name, (cd, ld) in ref.items():
        parts.append(f"   vs {name}: C_d {cd:.3f} ({(m['cd'] - cd) / cd:+.1%}), L/D {ld:.3f} ({(m['L/D'] - ld) / ld:+.1%})")
    return "\n".join(parts)


def picture(path, out_png, m):
    """Speed of the particles and streamlines of the last frame near the cylinder."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.interpolate import griddata

    run = quanta.load(path)
    sc = run.scene()
    f = run.frame(-1)[sc["fluid"][0]["name"]]
    xc, yc = m["centre"]
    x, v = f["x"], f["v"]
    box = [[xc - 3 * D, xc + 6 * D], [yc - 2.5 * D, yc + 2.5 * D]]
    sel = (x[:, 0] > box[0][0]) & (x[:, 0] < box[0][1]) & (x[:, 1] > box[1][0]) & (x[:, 1] < box[1][1])
    fig, ax = plt.subplots(figsize=(8, 4.6))
    sc_ = ax.scatter(x[sel, 0], x[sel, 1], c=np.hypot(v[sel, 0], v[sel, 1]), s=3, cmap="viridis")
    gx, gy = np.meshgrid(np.linspace(*box[0], 180), np.linspace(*box[1], 100))
    gu = griddata(x[sel], v[sel, 0], (gx, gy), method="linear")
    gv = griddata(x[sel], v[sel, 1], (gx, gy), method="linear")
    inside = (gx - xc) ** 2 + (gy - yc) ** 2 < m["R"] ** 2
    gu[inside] = np.nan
    gv[inside] = np.nan
    ax.streamplot(gx, gy, np.nan_to_num(gu), np.nan_to_num(gv), color="k", linewidth=0.5, density=1.6, arrowsize=0.6)
    ax.add_patch(plt.Circle((xc, yc), m["R"], color="0.3"))
    ax.set_aspect("equal")
    ax.set_xlim(*box[0])
    ax.set_ylim(*box[1])
    fig.colorbar(sc_, label="|v| (m/s)")
    ax.set_title(f"Re {m['re']}, D/dx {m['D/dx']:.0f} ({m['law']}): C_d {m['cd']:.3f}, L/D {m['L/D']:.2f}")
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
    return out_png


def errors(path):
    m = measure(path)
    ref = references()[m["re"]]["Dennis & Chang"]
    return {"cd": m["cd"], "L/D": m["L/D"], "cd_error": (m["cd"] - ref[0]) / ref[0],
            "ld_error": (m["L/D"] - ref[1]) / ref[1]}


def resolutions(outdir: Path, ratios=(8, 12, 16), res=(20, 40)):
    from quanta.bench.study import Case, plot_run_time_vs_error, run_study

    done = []
    for re in res:
        cases = [Case(f"Re {re}", [f"fluid.water.fill.spacing={D / r!r}", f"fluid.water.nu={U * D / re!r}"],
                      {"re": re, "D/dx": r}) for r in ratios]
        done += run_study(SCENE, cases, outdir / f"re{re}", errors=errors)
    refs = references()
    print(f"\n{'Re':>3} {'D/dx':>5} {'particles':>9} {'steps':>6} {'wall (s)':>9} {'C_d':>7} {'err':>7} {'L/D':>6} {'err':>7}"
          "   (errors against Dennis & Chang 1970)")
    for o in done:
        head = f"{o.case.meta['re']:3d} {o.case.meta['D/dx']:5d} {o.particles:9d} {o.steps:6d} {o.wall:9.1f}"
        if not o.stable:
            print(f"{head}  {o.message}")
            continue
        e = o.errors
        print(f"{head} {e['cd']:7.3f} {e['cd_error']:+7.1%} {e['L/D']:6.3f} {e['ld_error']:+7.1%}")
    png = plot_run_time_vs_error([o for o in done if o.stable],
                                 {"C_d": lambda e: abs(e["cd_error"]), "L/D": lambda e: abs(e["ld_error"])},
                                 outdir / "run_time_vs_error.png", f"viscous cylinder (Re {', '.join(map(str, res))}; D/dx {', '.join(map(str, ratios))})",
                                 "relative error against Dennis & Chang 1970",
                                 annotate=lambda o: f"{o.case.meta['D/dx']}")
    print(f"wrote {png}")
    for o in done:
        if o.stable and o.case.meta["D/dx"] == max(ratios):
            m = measure(o.path)
            png = outdir / f"re{m['re']}.png"
            print(f"wrote {picture(o.path, png, m)}")
            print(report(m, refs))
    return done


def domain(outdir: Path, ratio=8, re=20):
    """How far the boundaries are felt: the default 20 D x 16 D channel, twice as wide (a row of cylinders
    32 D apart), and with the inlet twice as far upstream (16 D); C_d and L/D of each."""
    from quanta.bench.study import Case, run_study

    common = [f"fluid.water.fill.spacing={D / ratio!r}", f"fluid.water.nu={U * D / re!r}"]
    wide = ["domain.box=[[0.0, 2.0], [0.0, 3.2]]", "fluid.water.fill.rectangle=[[0.0, 2.0], [0.0, 3.2]]",
            "solid.disc.genesis.box=[[0.75, 0.85], [1.55, 1.65]]", "solid.disc.group.held.region=[[0.7, 0.9], [1.5, 1.7]]"]
    far = ["domain.box=[[0.0, 2.8], [0.0, 1.6]]", "fluid.water.fill.rectangle=[[0.0, 2.8], [0.0, 1.6]]",
           "solid.disc.genesis.box=[[1.55, 1.65], [0.75, 0.85]]", "solid.disc.group.held.region=[[1.5, 1.7], [0.7, 0.9]]"]
    cases = [Case("20 D x 16 D (default)", common), Case("20 D x 32 D (H twice)", common + wide),
             Case("28 D x 16 D (inlet 16 D upstream)", common + far)]
    done = run_study(SCENE, cases, outdir / f"domain_re{re}", errors=errors)
    base = done[0].errors.get("cd") if done[0].stable else None
    print(f"Re {re}, D/dx {ratio}:")
    for o in done:
        if not o.stable:
            print(f"  {o.case.label}: {o.message}")
            continue
        e = o.errors
        rel = f", {e['cd'] / base - 1:+.2%} from the default" if base else ""
        print(f"  {o.case.label}: C_d {e['cd']:.4f} ({e['cd_error']:+.1%} from Dennis & Chang{rel}), L/D {e['L/D']:.3f} "
              f"({o.particles} particles, {o.wall:.0f} s)")
    return done


def paper(outdir: Path):
    """Re = 30 in the paper's 0.99 x 0.59 m channel: the paper's momentum law and boundary particles."""
    from quanta.bench.study import Case, run_study

    cases = [Case("boundary_particles", [], {"law": "boundary_particles"}),
             Case("momentum", ["coupling.0.name=momentum", "coupling.0.kn=1.0e7"], {"law": "momentum"})]
    done = run_study(PAPER, cases, outdir / "paper_re30")
    refs = references()[30]
    for o in done:
        if not o.stable:
            print(f"{o.case.label}: {o.message}")
            continue
        m = measure(o.path)
        print(report(m, {30: refs}))
        png = outdir / f"paper_re30_{o.case.label}.png"
        print(f"wrote {picture(o.path, png, m)}")
    return done


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="*")
    ap.add_argument("--resolutions", action="store_true")
    ap.add_argument("--domain", action="store_true", help="the default channel, twice as wide, inlet twice as far")
    ap.add_argument("--paper", action="store_true")
    ap.add_argument("--out", default="runs/viscous_cylinder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.resolutions:
        resolutions(out)
    if args.domain:
        domain(out)
    if args.paper:
        paper(out)
    refs = references()
    for path in args.runs:
        m = measure(path)
        print(report(m, refs))
        print(f"wrote {picture(path, Path(path).with_suffix('.png'), m)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
