"""Compare a shock-tube run with the exact Riemann solution; a resolution and component study.

    python examples/shock_tube/compare.py shock.h5      # L1 errors at the last frame + shock.png
    python examples/shock_tube/compare.py --study       # 3 resolutions x 2 kernel choices, with run times

The scene holds Sod's problem at x = 0.5 and its mirror image at x = 1.5 in a periodic
strip; particles with x >= 1 are compared with the mirrored exact solution. L1 error =
mean over all particles of |q - q_exact| (q = rho, u, p).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import quanta
from quanta_reference.exact import riemann_exact

HERE = Path(__file__).resolve().parent
SCENE = HERE / "scene.toml"
LEFT, RIGHT, GAMMA, X0 = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 1.4, 0.5


def exact_at(x, t):
    """Exact (rho, u, p) on the periodic strip: Sod at 0.5, its mirror at 1.5."""
    xm = np.where(x < 1.0, x, 2.0 - x)
    (rho, u, p), _ = riemann_exact(LEFT, RIGHT, GAMMA, xm, t, X0)
    return rho, np.where(x < 1.0, u, -u), p


def errors(path, frame=-1) -> dict:
    run = quanta.load(path)
    d = run.frame(frame)["gas"]
    t = run.times[frame]
    rho, u, p = exact_at(d["x"][:, 0], t)
    return {"t": float(t), "rho": float(np.mean(np.abs(d["rho"] - rho))),
            "u": float(np.mean(np.abs(d["v"][:, 0] - u))), "p": float(np.mean(np.abs(d["p"] - p)))}


def plot(path, out_png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = quanta.load(path)
    d = run.frame(-1)["gas"]
    t = run.times[-1]
    x = d["x"][:, 0]
    m = x < 1.0
    xs = np.linspace(0, 1, 1001)
    rho, u, p = exact_at(xs, t)
    e = p / ((GAMMA - 1) * rho)
    errs = errors(path)
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8), dpi=110)
    for ax, q, ex, name in zip(axes, (d["rho"], d["v"][:, 0], d["p"], d.get("e")), (rho, u, p, e),
                               ("density", "velocity", "pressure", "internal energy")):
        if q is not None:
            ax.plot(x[m], q[m], ".", ms=2, label="quanta SPH")
        ax.plot(xs, ex, "k-", lw=1, label="exact")
        ax.set_title(name)
        ax.set_xlabel("x")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"Sod shock tube, t = {t:.3g}: L1 rho {errs['rho']:.4f}, u {errs['u']:.4f}, p {errs['p']:.4f}")
    fig.savefig(out_png, bbox_inches="tight")
    plt.close(fig)


CHOICES = {
    "wendland_c2, h = 2 dx": ['sph.kernel={name="wendland_c2"}', "sph.h_over_dx=2.0"],
    "cubic_spline, h = 1.3 dx": ['sph.kernel={name="cubic_spline"}', "sph.h_over_dx=1.3"],
}


def study(outdir: Path, spacings=(0.005, 0.0025, 0.00125)):
    from quanta.workflows.study import Case, plot_run_time_vs_error, run_study

    cases = [Case(label, overrides + [f"fluid.gas.fill.spacing={dx}"], {"dx": dx})
             for label, overrides in CHOICES.items() for dx in spacings]
    done = run_study(SCENE, cases, outdir, errors=errors)
    rows = [(o.case.label, o.case.meta["dx"], o.particles, o.steps, o.wall, o.errors) for o in done]
    print()
    print(f"{'components':<26} {'dx':>8} {'particles':>9} {'steps':>6} {'wall (s)':>8} {'L1 rho':>8} {'L1 u':>8} {'L1 p':>8}")
    for label, dx, n, steps, wall, e in rows:
        print(f"{label:<26} {dx:8.4g} {n:9d} {steps:6d} {wall:8.2f} {e['rho']:8.4f} {e['u']:8.4f} {e['p']:8.4f}")
    png = plot_run_time_vs_error(done, {"L1 rho": lambda e: e["rho"]}, outdir / "run_time_vs_error.png",
                                 "Sod shock tube: run time against error", "L1 error of density")
    if png:
        print(f"\nwrote {png}")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", nargs="?")
    ap.add_argument("-o", "--output")
    ap.add_argument("--study", action="store_true", help="three resolutions x two kernels, with run times")
    ap.add_argument("--outdir", default="shock_tube_study")
    args = ap.parse_args(argv)
    if args.study:
        study(Path(args.outdir))
        return 0
    if not args.run:
        ap.error("give a run file, or --study")
    e = errors(args.run)
    print(f"t = {e['t']:.4g}: L1 errors rho {e['rho']:.4f}, u {e['u']:.4f}, p {e['p']:.4f}")
    png = args.output or str(Path(args.run).with_suffix(".png"))
    plot(args.run, png)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
