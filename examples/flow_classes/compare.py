"""The default scheme of each flow class on a case with an exact solution (docs/recipes.md).

    python examples/flow_classes/compare.py                 # run the four scenes (timed), print their errors
    python examples/flow_classes/compare.py couette.h5 ...  # errors of runs already made (scene told by its name)

Each scene names only the physics (kernel, EOS, viscosity of a viscous fluid, walls, gravity):
its numerical scheme is the default quanta fills in for its flow class (printed by quanta plan).

* couette.toml (confined): start-up Couette flow; L1 error of u at the particles against the
  exact series, over the fluid, per frame (sum |u - u_exact| / sum |u_exact|);
* hydrostatic.toml (free surface): a column at rest; L1 error of p at the particles against
  rho0 g (H - y) (sum |p - p_exact| / sum |p_exact|), and the largest speed over sqrt(g H);
* two_layer.toml (several fluids): two layers at rest in a closed box; the same measures
  (the exact pressure continuous across the interface, background pressure left out of the sums);
* sound_pulse.toml (compressible gas): the centre of the pulse (the excess density above half
  its peak, in the profile averaged over y) against x0 + c t: the speed from a straight-line fit
  over the frames, against c = sqrt(gamma p / rho); and the share of the peak kept.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

import quanta

HERE = Path(__file__).resolve().parent


def gravity(sc) -> float:
    """The downward acceleration of the scene's [body_force] (m/s^2)."""
    return -float(sc.get("body_force", {}).get("acceleration", [0.0, 0.0])[1])


def couette_exact(y, t, U=1.0, H=1.0, nu=0.1, terms=200):
    n = np.arange(1, terms + 1)[:, None]
    s = (
        2
        * U
        / (n * np.pi)
        * (-1.0) ** n
        * np.sin(n * np.pi * y[None, :] / H)
        * np.exp(-((n * np.pi / H) ** 2) * nu * t)
    ).sum(axis=0)
    return U * y / H + s


def couette(run) -> dict:
    sc = run.scene()
    f = sc["fluid"][0]
    nu = f["nu"]
    (y0, y1) = f["fill"]["rectangle"][1]
    U = next(w["velocity"][0] for w in sc["wall"] if any(w.get("velocity", [0.0, 0.0])))
    out = {}
    for i, t in enumerate(run.times):
        if t <= 0:
            continue
        d = run.frame(i)[f["name"]]
        ue = couette_exact(d["x"][:, 1] - y0, t, U=U, H=y1 - y0, nu=nu)
        out[f"L1 u at t = {t:g}"] = float(np.abs(d["v"][:, 0] - ue).sum() / np.abs(ue).sum())
    out["worst L1 u"] = max(out.values())
    return out


def _hydrostatic(run, exact) -> dict:
    """L1 of p against ``exact(set, y)`` and the largest speed over sqrt(g H), per frame of the second half."""
    sc = run.scene()
    G = gravity(sc)
    H = max(f["fill"]["rectangle"][1][1] for f in sc["fluid"])
    pb = sc["sph"]["eos"].get("background_pressure", 0.0)
    errs, speeds = [], []
    for i, t in enumerate(run.times):
        if t < 0.5 * run.times[-1]:
            continue
        frame = run.frame(i)
        num = den = 0.0
        vmax = 0.0
        for f in sc["fluid"]:
            d = frame[f["name"]]
            pe = exact(f["name"], d["x"][:, 1])
            num += np.abs(d["p"] - pb - pe).sum()
            den += np.abs(pe).sum()
            vmax = max(vmax, float(np.hypot(d["v"][:, 0], d["v"][:, 1]).max()))
        errs.append(num / den)
        speeds.append(vmax / math.sqrt(G * H))
    return {
        "L1 p (mean, second half)": float(np.mean(errs)),
        "L1 p (last frame)": errs[-1],
        "max speed / sqrt(g H) (second half)": float(max(speeds)),
    }


def hydrostatic(run) -> dict:
    sc = run.scene()
    f, G = sc["fluid"][0], gravity(sc)
    H = f["fill"]["rectangle"][1][1]
    out = _hydrostatic(run, lambda name, y: f["rho0"] * G * (H - y))
    h = run.history
    if "floor.p" in h:  # the floor sensor over the second half against the column's weight per width and rho0 g H
        t = np.asarray(h["time"])
        floor = float(np.mean(np.asarray(h["floor.p"])[t >= 0.5 * t[-1]]))
        width = f["fill"]["rectangle"][0][1] - f["fill"]["rectangle"][0][0]
        out["floor p / (g M / W) - 1 (second half)"] = floor / (G * float(h[f"{f['name']}.mass"][-1]) / width) - 1.0
        out["floor p / (rho0 g H) - 1 (second half)"] = floor / (f["rho0"] * G * H) - 1.0
    return out


def two_layer(run) -> dict:
    sc = run.scene()
    G = gravity(sc)
    fl = {f["name"]: f for f in sc["fluid"]}
    (hv, lt) = sorted(fl.values(), key=lambda f: -f["rho0"])
    yi = hv["fill"]["rectangle"][1][1]
    top = lt["fill"]["rectangle"][1][1]

    def exact(name, y):
        if name == lt["name"]:
            return lt["rho0"] * G * (top - y)
        return lt["rho0"] * G * (top - yi) + hv["rho0"] * G * (yi - y)

    return _hydrostatic(run, exact)


def pulse_profile(d, length, dx):
    """The density averaged over y in bins of one spacing along x: (bin centres, mean rho)."""
    n = max(1, round(length / dx))
    k = np.clip((d["x"][:, 0] / length * n).astype(int), 0, n - 1)
    prof = np.bincount(k, weights=d["rho"], minlength=n) / np.maximum(np.bincount(k, minlength=n), 1)
    return (np.arange(n) + 0.5) * length / n, prof


def sound_pulse(run) -> dict:
    """The pulse's centre (of the excess density above half its peak, in the y-averaged profile) per frame."""
    sc = run.scene()
    gamma = sc["sph"]["eos"].get("gamma", 1.4)
    c = math.sqrt(gamma * 1.0 / 1.0)  # p = rho = 1 in the gas at rest
    (x0, x1), _ = sc["domain"]["box"]
    dx = sc["fluid"][0]["fill"]["spacing"]
    ts, xs, peaks = [], [], []
    for i, t in enumerate(run.times):
        xb, prof = pulse_profile(run.frame(i)["gas"], x1 - x0, dx)
        ex = prof - np.median(prof)
        top = ex >= 0.5 * ex.max()
        ts.append(t)
        xs.append(float((ex[top] * xb[top]).sum() / ex[top].sum()) + x0)
        peaks.append(float(ex.max()))
    speed = float(np.polyfit(ts, xs, 1)[0])
    return {
        "speed error": speed / c - 1.0,
        "centre at end vs exact (m)": xs[-1] - (xs[0] + c * ts[-1]),
        "peak kept": peaks[-1] / peaks[0],
    }


CASES = {"couette": couette, "hydrostatic": hydrostatic, "two_layer": two_layer, "sound_pulse": sound_pulse}
CLASS = {
    "couette": "confined",
    "hydrostatic": "free surface",
    "two_layer": "several fluids",
    "sound_pulse": "compressible gas",
}


def errors(path) -> dict:
    name = Path(path).stem
    for key in CASES:
        if key in name:
            return CASES[key](quanta.load(path))
    raise SystemExit(f"{path}: no case named in the file name (one of {', '.join(CASES)})")


def run_all(outdir: Path):
    from quanta.workflows.study import Case, run_case

    outdir.mkdir(parents=True, exist_ok=True)
    rows = []
    for name, fn in CASES.items():
        o = run_case(HERE / f"{name}.toml", Case(name), outdir / f"{name}.h5")
        e = fn(quanta.load(o.path)) if o.stable else {}
        rows.append((name, o, e))
        print(
            f"{name} ({CLASS[name]}): {o.particles} particles, {o.steps} steps, {o.wall:.1f} s"
            + ("" if o.stable else f" -- {o.message}")
        )
        for k, v in e.items():
            print(f"    {k}: {v:.4g}")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="*")
    ap.add_argument("--outdir", default="flow_classes_runs")
    args = ap.parse_args(argv)
    if not args.runs:
        run_all(Path(args.outdir))
        return 0
    for p in args.runs:
        print(p)
        for k, v in errors(p).items():
            print(f"    {k}: {v:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
