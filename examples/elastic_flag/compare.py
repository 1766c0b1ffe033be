"""The elastic flag of Turek & Hron (2006) against the benchmark's tables (turek_hron_2006_fsi.csv).

    python examples/elastic_flag/compare.py --csm                 # CSM1 and CSM2 at 5, 9, 13 rows: table and
                                                                  # runs/elastic_flag/csm_run_time_vs_error.png
    python examples/elastic_flag/compare.py --csm RUN.h5 [...]    # the figures of finished CSM runs
    python examples/elastic_flag/compare.py --fsi RUN.h5 [...]    # FSI1-3: drag, lift, point A against the table;
                                                                  # RUN.png (y(t) and the forces), RUN_vorticity.png
    python examples/elastic_flag/compare.py --cfd                 # CFD2 (the flag held) at D/dx = 10, 14, 20:
                                                                  # runs/elastic_flag/cfd2_run_time_vs_error.png
    python examples/elastic_flag/compare.py --cfd RUN.h5 [...]    # the figures of finished cfd2.toml runs

Point A, where the benchmark reads the displacement, is the middle of the flag's tip face: here the midpoint of the
tip column's centre line moved out by a disc radius along the column's normal (the face's centre, turned with it).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
#: the flag: clamped at x = ROOT (where the cylinder's surface crosses its centre line), tip face at TIP, height
ROOT, TIP, Y0, H = 0.25, 0.6, 0.19, 0.02
#: the mean root over the flag's height (the cylinder's arc spans 0.2490-0.2500): the benchmark's flag is this much
#: longer on average than the clamped one here
ROOT_MEAN = 0.2 + float(np.mean(np.sqrt(0.05**2 - np.linspace(-0.01, 0.01, 2001) ** 2)))
ROWS = (5, 9, 13)  # the resolution study; the scenes' default is 9


def table_rows(name: str, case: str) -> list[dict]:
    """The rows of ``case`` in the reference table ``name`` beside this script (its # lines the header)."""
    with open(HERE / name) as f:
        return [r for r in csv.DictReader(line for line in f if not line.startswith("#")) if r["case"] == case]


def block_means(t, y, start: float, width: float) -> list[float]:
    """The means of ``y`` over consecutive ``width`` s blocks from ``start`` to the last time."""
    return [float(np.mean(y[(t >= a) & (t < a + width)])) for a in np.arange(start, t[-1] - 0.5 * width, width)]


def reference(case: str, full: bool = False) -> dict:
    """{quantity: mean} of ``case`` from the benchmark's table; ``full``: {quantity: (mean, amplitude, frequency)}."""
    rows = table_rows("turek_hron_2006_fsi.csv", case)
    if full:
        return {
            r["quantity"]: (
                float(r["mean"]),
                float(r["amplitude"]),
                float(r["frequency_hz"]) if r["frequency_hz"] else None,
            )
            for r in rows
        }
    return {r["quantity"]: float(r["mean"]) for r in rows}


def rows_overrides(rows: int) -> list[str]:
    """``--set`` overrides that build the flag of a CSM scene from ``rows`` rows of discs (odd: the clamp column
    then lies at ROOT exactly, the tip face at TIP)."""
    if rows % 2 == 0:
        raise ValueError("an odd number of rows puts a column of disc centres at the root x = 0.25")
    d = H / rows
    return [
        f"solid.0.genesis.radius={d / 2!r}",
        f"solid.0.genesis.box=[[{ROOT - 2.5 * d!r}, {TIP!r}], [{Y0!r}, {Y0 + H!r}]]",
        f"solid.0.group.0.region=[[0.0, {ROOT + 0.25 * d!r}], [0.0, 0.3]]",
    ]


def point_a(run) -> np.ndarray:
    """Displacement (m) of point A at the run's last frame."""
    first, last = run.frame(0)["flag"], run.frame(len(run.times) - 1)["flag"]
    x0 = first["x"]
    tip = np.nonzero(np.abs(x0[:, 0] - x0[:, 0].max()) < 1e-9)[0]
    tip = tip[np.argsort(x0[tip, 1])]
    r = float(first["r"][tip[0]])

    def a(x):
        axis = x[tip[-1]] - x[tip[0]]  # along the column, bottom to top
        normal = np.array([axis[1], -axis[0]]) / np.hypot(*axis)  # outward (the column's right)
        return 0.5 * (x[tip[0]] + x[tip[-1]]) + r * normal

    return a(last["x"]) - a(x0)


def figures(run_file) -> dict:
    """Point A's displacement at rest and its errors against the table, the run's size and time."""
    import quanta

    run = quanta.load(run_file)
    scene = run.scene()
    case = "CSM1" if abs(scene["bpm"]["bond"]["stiffness"]["young"] - 1.4e6) < 1 else "CSM2"
    ref = reference(case)
    u = point_a(run)
    rows = int(round(H / (2 * float(run.frame(0)["flag"]["r"][0]))))
    return {
        "file": str(run_file),
        "case": case,
        "rows": rows,
        "ux": float(u[0]),
        "uy": float(u[1]),
        "ex": float(u[0] / ref["ux"] - 1),
        "ey": float(u[1] / ref["uy"] - 1),
        "ref": ref,
        "steps": int(run.steps[-1]),
        "t": float(run.times[-1]),
        "wall": run.wall_time(),
        "rest": any("at rest" in e for e in run.events),
    }


def study(outdir: Path, rows=ROWS) -> list[dict]:
    """CSM1 and CSM2 at each number of rows: the figures of each run, and the run time against error plot."""
    from quanta.workflows.study import Case, plot_run_time_vs_error, run_study

    figs, done = [], []
    for case in ("csm1", "csm2"):
        cases = [Case(case.upper(), rows_overrides(n), {"rows": n}) for n in rows]
        outs = run_study(HERE / f"{case}.toml", cases, outdir / case, errors=figures)
        done += outs
        figs += [{**o.errors, "wall": o.wall} for o in outs if o.stable]
    png = plot_run_time_vs_error(
        done,
        {"ux": lambda e: abs(e["ex"]), "uy": lambda e: abs(e["ey"])},
        outdir / "csm_run_time_vs_error.png",
        "Turek & Hron CSM1 / CSM2: the flag alone",
        "|error| of point A's displacement",
        annotate=lambda o: f"{o.case.meta['rows']} rows",
    )
    if png:
        print(f"wrote {png}")
    return figs


def report(figs: list[dict]) -> None:
    print(
        f"point A's displacement at rest against Turek & Hron (clamped at x = {ROOT}; the benchmark's root, the "
        f"cylinder's arc, is on average {1e3 * (ROOT - ROOT_MEAN):.2f} mm nearer the cylinder: the flag here is "
        f"{(TIP - ROOT) / (TIP - ROOT_MEAN) - 1:+.2%} long, about {4 * ((TIP - ROOT) / (TIP - ROOT_MEAN) - 1):+.1%} "
        "in uy)"
    )
    print("| case | rows | disc (mm) | ux (mm) | vs table | uy (mm) | vs table | steps | simulated (s) | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for f in figs:
        print(
            f"| {f['case']} | {f['rows']} | {1e3 * H / f['rows']:.3f} | {1e3 * f['ux']:.4f} | {f['ex']:+.2%} | "
            f"{1e3 * f['uy']:.3f} | {f['ey']:+.2%} | {f['steps']} | {f['t']:.3f}{'' if f['rest'] else ' (not at rest)'} | "
            f"{f['wall']:.1f} |"
        )
    for case in sorted({f["case"] for f in figs}):
        ref = figs[[f["case"] for f in figs].index(case)]["ref"]
        print(f"{case}: table ux {1e3 * ref['ux']:.4f} mm, uy {1e3 * ref['uy']:.3f} mm")


# -- the flag in the channel (FSI1-3) ------------------------------------------------------------------------------
FSI_CASES = {(1000.0, 1.4e6): "FSI1", (10000.0, 1.4e6): "FSI2", (1000.0, 5.6e6): "FSI3"}
QUANTITIES = {
    "ux": ("ax", 1e3, "mm"),
    "uy": ("ay", 1e3, "mm"),
    "drag": ("drag", 1.0, "N/m"),
    "lift": ("lift", 1.0, "N/m"),
}


def fsi_case(scene: dict) -> str:
    flag = next(s for s in scene["solid"] if s["name"] == "flag")
    key = (float(flag["bulk_density"]), float(scene["bpm"]["bond"]["stiffness"]["young"]))
    return FSI_CASES[key]


def periodic(t, y, window: float):
    """Mean, amplitude and frequency over the last ``window`` seconds, as the benchmark defines them: the frequency
    from the largest peak of the spectrum (Hann window, zero-padded 8 times), mean and amplitude from the last
    period's extremes, (max + min) / 2 and (max - min) / 2, of the signal smoothed over a twentieth of the period
    (the particle noise of the forces would otherwise set the extremes)."""
    keep = t >= t[-1] - window
    t, y = t[keep], y[keep]
    dt = float(np.median(np.diff(t)))
    n = 8 * y.size
    spectrum = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(y.size), n))
    freq = np.fft.rfftfreq(n, dt)
    ok = freq >= 1.5 / window  # at least one and a half periods in the window
    if not ok.any():
        return float(y.mean()), float(0.5 * np.ptp(y)), float("nan")
    f = float(freq[ok][np.argmax(spectrum[ok])])
    width = max(1, int(round(1.0 / (20.0 * f * dt))))
    smooth = np.convolve(y, np.ones(width) / width, mode="same")
    last = (t >= t[-1] - 1.0 / f - 0.5 * width * dt) & (t <= t[-1] - 0.5 * width * dt)
    return float(0.5 * (smooth[last].max() + smooth[last].min())), float(0.5 * np.ptp(smooth[last])), f


def fsi_figures(run_file, window: float | None = None) -> dict:
    """Drag, lift and point A's displacement against the table: time averages over the last half (FSI1, with the
    standard deviation of its 0.5 s means in place of the amplitude), or
    mean, amplitude and frequency over the last ``window`` s (FSI2, FSI3: default the last 2 s); the fluid particles
    inside the flag at every frame."""
    import quanta
    from quanta_coupling.measures import fluid_inside

    run = quanta.load(run_file)
    case = fsi_case(run.scene())
    ref = reference(case, full=True)
    h = run.history
    t = np.asarray(h["time"])
    out = {
        "file": str(run_file),
        "case": case,
        "t_end": float(t[-1]),
        "wall": run.wall_time(),
        "steps": int(run.steps[-1]),
        "spacing": float(run.scene()["fluid"][0]["fill"]["spacing"]),
        "particles": int(run.frame(0)["water"]["x"].shape[0]),
        "ref": ref,
        "values": {},
    }
    for q, (col, _, _) in QUANTITIES.items():
        y = np.asarray(h[col])
        if case == "FSI1":  # the last half (the drag is steady from t = 3 s); the spread of its 0.5 s means
            keep = t >= 0.5 * t[-1]
            blocks = block_means(t, y, 0.5 * t[-1], 0.5)
            mean, amp, freq = float(np.mean(y[keep])), float(np.std(blocks)), None
        else:
            mean, amp, freq = periodic(t, y, window or 2.0)
        out["values"][q] = (mean, amp, freq)
    out["inside"] = fluid_inside(run, "water", "flag")
    out["inside_deep"] = fluid_inside(run, "water", "flag", skin=0.5)
    if case == "FSI1":
        out["poisson"] = poisson_shortfall(run, t_from=0.5 * t[-1])
    return out


def poisson_shortfall(run, t_from: float) -> dict:
    """What a Poisson ratio 0 lattice misses of point A's ux: the mean pressure of the flag's boundary particles over
    the frames from ``t_from`` (the water all round the flag), p, and nu (1 + nu) p L / E, the difference between
    the plane-strain continuum's shortening under p on all faces, (1 + nu)(1 - 2 nu) p L / E, and the lattice's of the
    same plate modulus, (1 - nu^2) p L / E (L = 0.35 m, the flag's length)."""
    stiffness = run.scene()["bpm"]["bond"]["stiffness"]
    young, nu = float(stiffness["young"]), float(stiffness["poisson"])
    frames = [i for i, ti in enumerate(run.times) if ti >= t_from]
    p = float(np.mean([np.mean(run.frame(i)["flag_boundary"]["p"]) for i in frames]))
    return {"p": p, "frames": len(frames), "dux": nu * (1.0 + nu) * p * 0.35 / young}


def fsi_report(f: dict) -> None:
    print(
        f"{f['file']}: {f['case']}, fluid spacing {1e3 * f['spacing']:.3g} mm ({f['particles']} water particles), "
        f"to t = {f['t_end']:.2f} s, {f['steps']} steps, {f['wall']:.0f} s wall"
    )
    steady = f["case"] == "FSI1"
    head = (
        "| quantity | here (spread of 0.5 s means) | table | error |"
        if steady
        else "| quantity | mean here | table | amplitude here | table | vs table | frequency here (Hz) | table | vs table |"
    )
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for q, (_col, scale, unit) in QUANTITIES.items():
        (m, a, fr), (rm, ra, rf) = f["values"][q], f["ref"][q]
        if steady:
            print(f"| {q} ({unit}) | {scale * m:.4g} (+- {scale * a:.2g}) | {scale * rm:.4g} | {m / rm - 1:+.1%} |")
        else:
            print(
                f"| {q} ({unit}) | {scale * m:.4g} | {scale * rm:.4g} | {scale * a:.4g} | {scale * ra:.4g} | "
                f"{a / ra - 1:+.1%} | {fr:.3g} | {rf:.3g} | {fr / rf - 1:+.1%} |"
            )
    if "poisson" in f:
        pf, ux, rux = f["poisson"], f["values"]["ux"][0], f["ref"]["ux"][0]
        print(
            f"the water about the flag: {pf['p']:.1f} Pa on average over {pf['frames']} frames; the lattice's "
            f"Poisson ratio 0 shortens point A by nu (1 + nu) p L / E = {1e3 * pf['dux']:.4f} mm against the "
            f"continuum; ux + that = {1e3 * (ux + pf['dux']):.4f} mm ({(ux + pf['dux']) / rux - 1:+.1%} of the table)"
        )
    from quanta_coupling.measures import inside_summary

    print(inside_summary(f["inside"], f["inside_deep"], "flag"))


def fsi_plots(run_file, f: dict) -> list[Path]:
    """The tip's y(t) (and x(t)) against the table's mean +- amplitude, drag and lift; the vorticity at the last
    frame with the flag."""
    import quanta
    from quanta.plotting import pyplot

    plt = pyplot()

    run = quanta.load(run_file)
    h = run.history
    t = np.asarray(h["time"])
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, (q, (col, scale, unit)) in zip(axes, QUANTITIES.items()):
        rm, ra, _ = f["ref"][q]
        ax.plot(t, scale * np.asarray(h[col]), "C0", lw=0.8, label="here")
        ax.axhspan(scale * (rm - ra), scale * (rm + ra), color="C1", alpha=0.2, lw=0)
        for v in (rm,) if ra == 0 else (rm - ra, rm + ra):
            ax.axhline(scale * v, color="C1", lw=0.8, ls="--")
        ax.set_ylabel(f"{q} ({unit})")
    axes[0].plot([], [], "C1--", label="Turek & Hron: mean +- amplitude")
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"{f['case']}: point A and the forces on cylinder + flag")
    fig.tight_layout()
    out = [Path(run_file).with_suffix(".png")]
    fig.savefig(out[0], dpi=110)
    plt.close(fig)
    picture = Path(run_file).with_name(Path(run_file).stem + "_vorticity.png")
    out.append(vorticity_picture(run, len(run.times) - 1, picture))
    return out


def vorticity_picture(run, i: int, path: Path) -> Path:
    """The fluid's vorticity at frame ``i``, from its velocities interpolated onto a grid, with cylinder and flag."""
    from scipy.interpolate import griddata

    from quanta.plotting import pyplot

    plt = pyplot()

    fr = run.frame(i)
    w = fr["water"]
    dx = float(run.scene()["fluid"][0]["fill"]["spacing"])
    gx, gy = np.meshgrid(np.arange(0.0, 2.5, dx), np.arange(0.0, 0.41, dx))
    u = griddata(w["x"], w["v"][:, 0], (gx, gy), method="linear")
    v = griddata(w["x"], w["v"][:, 1], (gx, gy), method="linear")
    omega = np.gradient(v, dx, axis=1) - np.gradient(u, dx, axis=0)
    fig, ax = plt.subplots(figsize=(12, 2.6))
    lim = np.nanpercentile(np.abs(omega), 99)
    m = ax.pcolormesh(gx, gy, omega, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="auto")
    for name, colour in (("cylinder_boundary", "k"), ("flag", "k")):
        if name in fr:
            ax.scatter(fr[name]["x"][:, 0], fr[name]["x"][:, 1], s=0.5, c=colour)
    ax.set_aspect("equal")
    ax.set_xlim(0, 2.5)
    ax.set_ylim(0, 0.41)
    fig.colorbar(m, ax=ax, label="vorticity (1/s)", fraction=0.02)
    ax.set_title(f"t = {run.times[i]:.2f} s")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# -- the flag held: the fluid's half of the benchmark (CFD2) -------------------------------------------------------
#: the resolution study's fluid spacings (m), whole numbers of them across the channel (0.41 m): D/dx = 10, 14.1, 20
CFD_SPACINGS = (0.01, 0.41 / 58, 0.005)
CFD_WINDOW = 1.5  # s: the mean over the run's last this many seconds


def cfd_reference(case: str) -> dict:
    """{quantity: value} of ``case`` (CFD1, CFD2) from turek_hron_2006_cfd.csv."""
    return {r["quantity"]: float(r["value"]) for r in table_rows("turek_hron_2006_cfd.csv", case)}


def mean_inflow(scene: dict) -> float:
    """The inflow's mean speed U: the benchmark's parabola peaks at 1.5 U on the centre line."""
    inlet = next(b for b in scene["open_boundary"] if b["model"]["name"] == "velocity_inlet")
    return float(eval(str(inlet["model"]["velocity"][0]), {"__builtins__": {}}, {"y": 0.205})) / 1.5


def cfd_figures(run_file, window: float = CFD_WINDOW) -> dict:
    """Drag and lift on the held cylinder + flag: the mean over the last ``window`` s, the spread of its 0.25 s
    means, and the change from the window's first half to its second (how steady the run is), against the table."""
    import quanta

    run = quanta.load(run_file)
    scene = run.scene()
    u = mean_inflow(scene)
    case = {0.2: "CFD1", 1.0: "CFD2"}[round(u, 3)]
    h = run.history
    t = np.asarray(h["time"])
    keep = t >= t[-1] - window
    half = t >= t[-1] - 0.5 * window
    ref = cfd_reference(case)
    spacing = float(scene["fluid"][0]["fill"]["spacing"])
    shifting = scene["sph"].get("shifting")
    variant = "no shifting"
    if shifting:
        variant = f"shifting C {shifting.get('coefficient', 0.1):g}" + (
            ", in continuity" if shifting.get("in_continuity") else ""
        )
    out = {
        "file": str(run_file),
        "case": case,
        "t_end": float(t[-1]),
        "wall": run.wall_time(),
        "steps": int(run.steps[-1]),
        "spacing": spacing,
        "d_over_dx": 0.1 / spacing,
        "particles": int(run.frame(0)["water"]["x"].shape[0]),
        "ref": ref,
        "variant": variant,
    }
    # the water in the channel: its mass against the start, and how much more leaves than enters over the window
    # (a steady channel holds its mass; shifting outside the continuity equation lets the particles' spacing
    # drift from their density, and the channel then drains: docs/components/shifting-shifting.md)
    mass = np.asarray(h["water.mass"])
    span = t[keep][-1] - t[keep][0]
    flux_in = (h["inlet.mass_in"][-1] - np.asarray(h["inlet.mass_in"])[keep][0]) / span
    flux_out = (h["outlet.mass_out"][-1] - np.asarray(h["outlet.mass_out"])[keep][0]) / span
    out["mass"] = {"ratio": float(mass[-1] / mass[0]), "in": float(flux_in), "out": float(flux_out)}
    for q in ("drag", "lift"):
        y = np.asarray(h[q])
        blocks = block_means(t, y, t[-1] - window, 0.25)
        mean = float(np.mean(y[keep]))
        out[q] = {
            "mean": mean,
            "spread": float(np.std(blocks)),
            "error": mean / ref[q] - 1.0,
            "drift": float(np.mean(y[half]) - np.mean(y[keep & ~half])),
        }
    return out


def cfd_report(figs: list[dict]) -> None:
    """A table of the runs, finest last, and the observed order of the drag's convergence from three spacings."""
    figs = sorted(figs, key=lambda f: -f["spacing"])
    print(f"the flag held (CFD), drag and lift on cylinder + flag over each run's last {CFD_WINDOW} s:")
    print(
        "| case | dx (mm) | D/dx | fluid model | water particles | steps | wall (s) | drag (N/m) | vs table | "
        "lift (N/m) | vs table |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for f in figs:
        d, li = f["drag"], f["lift"]
        print(
            f"| {f['case']} | {1e3 * f['spacing']:.3g} | {f['d_over_dx']:.3g} | {f['variant']} | {f['particles']} | "
            f"{f['steps']} | "
            f"{f['wall']:.0f} | {d['mean']:.2f} +- {d['spread']:.2f} (drift {d['drift']:+.2f}) | {d['error']:+.1%} | "
            f"{li['mean']:.2f} +- {li['spread']:.2f} | {li['error']:+.1%} |"
        )
    for f in figs:
        ms = f["mass"]
        print(
            f"{f['file']}: the water's mass {ms['ratio'] - 1:+.1%} against the start; over the window "
            f"{ms['in']:.1f} kg/s in, {ms['out']:.1f} kg/s out ({ms['out'] / ms['in'] - 1:+.1%})"
        )
    for case in sorted({f["case"] for f in figs}):
        ref = next(f["ref"] for f in figs if f["case"] == case)
        print(f"{case}: table drag {ref['drag']} N/m, lift {ref['lift']} N/m")
    for case, variant in sorted({(f["case"], f["variant"]) for f in figs}):
        runs = [f for f in figs if (f["case"], f["variant"]) == (case, variant)]
        ref = runs[0]["ref"]
        if len({f["spacing"] for f in runs}) == len(runs) >= 3:
            (a, b, c), (ha, hb, hc) = [f["drag"]["mean"] for f in runs[-3:]], [f["spacing"] for f in runs[-3:]]
            if (a - b) * (b - c) > 0 and abs(ha / hb - hb / hc) < 0.05 * ha / hb:
                order = float(np.log((a - b) / (b - c)) / np.log(ha / hb))
                limit = c + (c - b) / ((hb / hc) ** order - 1.0)
                print(
                    f"{case}, {variant}: the drag's observed order from the three finest spacings {order:.2f}; "
                    "extrapolated to "
                    f"dx = 0: {limit:.2f} N/m ({limit / ref['drag'] - 1:+.1%} of the table)"
                )
            else:
                print(f"{case}, {variant}: the drag is not monotone over the three finest spacings: no order")


def cfd_study(outdir: Path, spacings=CFD_SPACINGS) -> list[dict]:
    """cfd2.toml at each fluid spacing: the figures of each run and the run time against error plot."""
    from quanta.workflows.study import Case, plot_run_time_vs_error, run_study

    cases = [Case("CFD2", [f"fluid.0.fill.spacing={s!r}"], {"dx": s}) for s in spacings]
    outs = run_study(HERE / "cfd2.toml", cases, outdir / "cfd2", errors=cfd_figures)
    png = plot_run_time_vs_error(
        outs,
        {"drag": lambda e: abs(e["drag"]["error"]), "lift": lambda e: abs(e["lift"]["error"])},
        outdir / "cfd2_run_time_vs_error.png",
        "Turek & Hron CFD2: the flag held, Re 100",
        "|error| of the force on cylinder + flag",
        annotate=lambda o: f"D/dx = {0.1 / o.case.meta['dx']:.3g}",
    )
    if png:
        print(f"wrote {png}")
    return [{**o.errors, "wall": o.wall} for o in outs if o.stable]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--csm", action="store_true", help="the flag alone, CSM1 and CSM2")
    ap.add_argument("--fsi", action="store_true", help="the flag in the channel: finished runs of fsi1/2/3.toml")
    ap.add_argument("--cfd", action="store_true", help="the flag held: finished runs of cfd2.toml, or the study")
    ap.add_argument("--window", type=float, default=None, help="FSI2/3: the last this many seconds (default 2)")
    ap.add_argument("runs", nargs="*", help="finished runs (default: run the study)")
    ap.add_argument("--outdir", default="runs/elastic_flag", help="where the study's runs go")
    a = ap.parse_args(argv)
    if a.fsi:
        if not a.runs:
            ap.error("--fsi needs run files (quanta run examples/elastic_flag/fsi1.toml -o fsi1.h5)")
        for run_file in a.runs:
            f = fsi_figures(run_file, a.window)
            fsi_report(f)
            for p in fsi_plots(run_file, f):
                print(f"wrote {p}")
        return
    if a.cfd:
        cfd_report([cfd_figures(f) for f in a.runs] if a.runs else cfd_study(Path(a.outdir)))
        return
    if not a.csm:
        ap.error("say which case: --csm, --fsi or --cfd")
    figs = [figures(f) for f in a.runs] if a.runs else study(Path(a.outdir))
    report(figs)


if __name__ == "__main__":
    main()
