"""Dam break: the surge front against Martin & Moyce (1952), and beside another code's run.

    python examples/dam_break/compare.py RUN.h5                    # front error, plot front.png beside RUN.h5
    python examples/dam_break/compare.py RUN.h5 --pysph OUTDIR     # and PySPH's dam_break_2d output, same metric

The front Z is the largest x of the water (as PySPH's own example measures it), counted from the column's
start: Z/a = 1 + (x_max(t) - x_max(0)) / a, so both codes start at Z/a = 1 whatever their particles' offsets
from the wall.  T = t sqrt(2 g / a).  The error at each measured point is |Z_sim - Z_exp| / Z_exp, Z_sim
interpolated linearly between frames; ``front_error`` is the largest over both of Martin & Moyce's series for
T in [0.8, T_end] (their first points are at T = 0.83-0.85), ``front_rms`` their root mean square.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
_rows = [r for r in (HERE / "martin_moyce_1952_n2.csv").read_text().splitlines() if r and not r.startswith("#")]
_data = np.array([[float(v) for v in r.split(",")] for r in _rows[1:]])  # (the first row names the columns)
MARTIN_MOYCE = {int(s): _data[_data[:, 0] == s][:, 1:] for s in np.unique(_data[:, 0])}  # series: (T, Z/a)


def problem(run) -> dict:
    """Column width a (m) and gravity g (m/s^2) from a run's own recorded scene."""
    sc = run.scene()
    water = sc["fluid"][0]
    (x0, x1), _ = water["fill"]["rectangle"]
    return {"a": x1 - x0, "g": -sc["body_force"]["acceleration"][1], "name": water["name"]}


def front(path) -> dict:
    """T and Z/a at every frame of a quanta run."""
    import quanta

    run = quanta.load(path)
    pb = problem(run)
    xmax = np.array([run.frame(i)[pb["name"]]["x"][:, 0].max() for i in range(len(run.times))])
    return {"T": np.asarray(run.times) * math.sqrt(2 * pb["g"] / pb["a"]), "Z": 1 + (xmax - xmax[0]) / pb["a"]}


def pysph_front(outdir, a: float = 1.0, g: float = 9.81) -> dict:
    """T and Z/a at every output file of PySPH's dam_break_2d (its .npz files, array 'fluid')."""
    files = sorted(Path(outdir).glob("*_[0-9]*.npz"), key=lambda p: int(p.stem.rsplit("_", 1)[1]))
    if not files:
        raise SystemExit(f"{outdir}: no PySPH output files (*_NNNNN.npz)")
    t, xmax = [], []
    for f in files:
        with np.load(f, allow_pickle=True) as d:
            t.append(float(d["solver_data"].item()["t"]))
            xmax.append(float(np.max(d["particles"].item()["fluid"]["arrays"]["x"])))
    xmax = np.array(xmax)
    return {"T": np.array(t) * math.sqrt(2 * g / a), "Z": 1 + (xmax - xmax[0]) / a}


def front_errors(fr: dict) -> dict:
    """The largest and the RMS relative error of Z/a against both series, for T in [0.8, the run's last T]."""
    rel = []
    for pts in MARTIN_MOYCE.values():
        sel = pts[(pts[:, 0] >= 0.8) & (pts[:, 0] <= fr["T"][-1])]
        rel += list(np.abs(np.interp(sel[:, 0], fr["T"], fr["Z"]) - sel[:, 1]) / sel[:, 1])
    rel = np.array(rel)
    return {"front_error": float(rel.max()), "front_rms": float(np.sqrt(np.mean(rel ** 2))), "points": len(rel),
            "T_end": float(fr["T"][-1])}


def errors(path) -> dict:
    """The figures a sweep's table takes (``--metric examples/dam_break/compare.py:errors``)."""
    e = front_errors(front(path))
    return {"front_error": e["front_error"], "front_rms": e["front_rms"]}


def plot(curves: dict, out_png) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.2))
    for (label, fr), style in zip(curves.items(), ("-", "--", ":")):
        ax.plot(fr["T"], fr["Z"], style, label=label)
    for s, pts in MARTIN_MOYCE.items():
        ax.plot(pts[:, 0], pts[:, 1], "os"[s - 1], mfc="none", label=f"Martin & Moyce 1952, series {s}")
    tmax = max(fr["T"][-1] for fr in curves.values())
    ax.set(xlim=(0, tmax * 1.05), ylim=(0.9, 1 + 1.1 * max(fr["Z"].max() - 1 for fr in curves.values())),
           xlabel=r"$T = t\sqrt{2g/a}$", ylabel=r"front $Z/a$", title="Dam break, column 2a x a: surge front")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out_png, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", help="a quanta run file of examples/dam_break/martin_moyce.toml")
    ap.add_argument("--pysph", metavar="OUTDIR", help="PySPH dam_break_2d's output folder, compared the same way")
    ap.add_argument("--plot", metavar="PNG", help="the front plot (default: front.png beside the run file)")
    args = ap.parse_args(argv)
    curves = {"quanta": front(args.run)}
    if args.pysph:
        curves["PySPH dam_break_2d"] = pysph_front(args.pysph)
    for label, fr in curves.items():
        e = front_errors(fr)
        print(f"{label:<20} front error vs Martin & Moyce: largest {100 * e['front_error']:.1f} %, "
              f"RMS {100 * e['front_rms']:.1f} % ({e['points']} points, T <= {e['T_end']:.2f})")
    out = Path(args.plot) if args.plot else Path(args.run).with_name("front.png")
    plot(curves, out)
    print(f"plot: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
