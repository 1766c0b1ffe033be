"""Surface tension: the drop's pressure jump against Laplace, its shape, the spurious currents.

    python examples/third_party_surface_tension/compare.py drop.h5            # the figures of a run
    python examples/third_party_surface_tension/compare.py --resolutions      # dx = 1/40, 1/80, 1/120: runs and table

The jump is the mean pressure of the drop's particles within R/2 of its centre less that of the outer fluid's
particles farther than R + 0.1 m from it (periodic distances), against sigma / R with R = sqrt(A / pi), A the
drop's area (its particle count times dx^2). The shape: the largest distance of a drop particle from the centre,
less R, in spacings (a square drop of this area starts at 0.35 / 0.28 of R). The spurious currents: the
largest speed over the last frame, against sigma / mu.
"""
from __future__ import annotations

import argparse
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def figures(path, frame: int = -1) -> dict:
    import quanta

    run = quanta.load(path)
    sc = run.scene()
    sigma = sc["sph"]["surface_tension"]["sigma"]
    fluids = {f["name"]: f for f in sc["fluid"]}
    dx, mu = fluids["drop"]["fill"]["spacing"], fluids["drop"]["rho0"] * fluids["drop"]["nu"]
    (x0, x1), (y0, y1) = sc["domain"]["box"]
    period = np.array([x1 - x0, y1 - y0])
    fr = run.frame(frame)
    d, o = fr["drop"], fr["outer"]
    ref = d["x"][0]
    q = d["x"] - ref
    q -= period * np.round(q / period)
    centre = ref + q.mean(axis=0)

    def dist(x):
        r = x - centre
        r -= period * np.round(r / period)
        return np.hypot(r[:, 0], r[:, 1])

    R = math.sqrt(len(d["x"]) * dx * dx / math.pi)
    rd, ro = dist(d["x"]), dist(o["x"])
    jump = float(d["p"][rd < R / 2].mean() - o["p"][ro > R + 0.1].mean())
    speed = float(max(np.hypot(*d["v"].T).max(), np.hypot(*o["v"].T).max()))
    return {"t": float(run.times[frame]), "R": R, "R_over_dx": R / dx, "jump": jump, "laplace": sigma / R,
            "jump_error": jump / (sigma / R) - 1.0, "shape": float((rd.max() - R) / dx),
            "spurious": speed / (sigma / mu)}


def errors(path) -> dict:
    f = figures(path)
    return {"jump_error": f["jump_error"], "shape": f["shape"], "spurious": f["spurious"]}


def resolutions(out: Path, spacings=(0.025, 0.0125, 1 / 120)) -> list[dict]:
    out.mkdir(exist_ok=True)
    rows = []
    for dx in spacings:
        h5 = out / f"drop_{dx:.5f}.h5"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "quanta.cli", "run", str(HERE / "drop.toml"), "-o", str(h5), "--force",
                        "--set", f"fluid.outer.fill.spacing={dx}", "--set", f"fluid.drop.fill.spacing={dx}"], check=True)
        rows.append({**figures(h5), "dx": dx, "wall": time.perf_counter() - t0})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", nargs="?", help="a run file of drop.toml")
    ap.add_argument("--resolutions", action="store_true", help="run three spacings and print the table")
    ap.add_argument("-o", "--output", default="drop_study", help="folder of --resolutions' runs")
    args = ap.parse_args(argv)
    rows = resolutions(Path(args.output)) if args.resolutions else [figures(args.run)]
    print(f"{'R/dx':>6} {'t s':>5} {'dp Pa':>8} {'sigma/R':>8} {'error':>7} {'shape dx':>8} {'|v|max mu/sigma':>15} {'wall s':>7}")
    for r in rows:
        print(f"{r['R_over_dx']:6.1f} {r['t']:5.2f} {r['jump']:8.4f} {r['laplace']:8.4f} {100 * r['jump_error']:6.2f}% "
              f"{r['shape']:8.2f} {r['spurious']:15.2e} {r.get('wall', float('nan')):7.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
