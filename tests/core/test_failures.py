"""Blow-up detection, Ctrl-C and kill -9: the output file survives all of them."""

import contextlib
import os
import re
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

import quanta
from quanta.cli import main
from quanta.errors import SimulationError
from quanta.io.layout import complete_frames
from quanta.scene import load_scene
from quanta.simulation import Simulation


def test_blow_up_is_detected_and_reported(channel_toml, write_scene, tmp_path):
    # the viscous limit here is about 5e-4 s: a fixed step 100x larger is unstable
    path = write_scene(channel_toml + "\n[time_step]\nfixed = 5.0e-2\n")
    out = tmp_path / "boom.h5"
    result = CliRunner().invoke(
        main, ["run", str(path), "-o", str(out), "--set", "run.end_time=10.0", "--set", "run.output_every_steps=2"]
    )
    assert result.exit_code == 3, result.output
    msg = result.output
    assert "Traceback" not in msg
    m = re.search(
        r"numerical blow-up at step (\d+), t = ([0-9.e+-]+) s: particle set '(\w+)', particle id (\d+): (\w+)", msg
    )
    assert m, msg
    step = int(m.group(1))
    assert step <= 20  # within a few steps of the first unstable one
    assert m.group(3) in ("water", "bottom", "top")
    assert any(q in msg for q in ("density", "velocity", "speed", "position"))
    assert "output kept" in msg
    run = quanta.load(out)
    assert run.frame_kind[-1] == 1 and np.all(run.frame_kind[:-1] == 0)
    assert len(run) >= 2
    good = run.frame(-1)["water"]
    assert np.all(np.isfinite(good["v"])) and np.all(np.isfinite(good["rho"]))
    assert run.steps[-1] < step
    assert run.events[-1].startswith("blew up")
    with h5py.File(out, "r"):
        pass  # closed cleanly


def test_blow_up_raises_in_python(channel_toml, write_scene):
    sim = Simulation(
        load_scene(write_scene(channel_toml + "\n[time_step]\nfixed = 5.0e-2\n"), overrides=["run.end_time=10"])
    )
    with pytest.raises(SimulationError, match="numerical blow-up at step"):
        sim.run(progress=False)


def test_particle_leaving_the_domain_is_reported(write_scene, tmp_path):
    text = """
    [run]
    end_time = 1.0
    progress = false
    [domain]
    box = [[0.0, 1.0], [0.0, 1.0]]
    [sph]
    kernel = { name = "cubic_spline" }
    eos = { name = "tait", c0 = 20.0 }
    [[fluid]]
    name = "jet"
    rho0 = 1000.0
    velocity = [1.0, 0.0]
    fill = { rectangle = [[0.4, 0.6], [0.4, 0.6]], spacing = 0.05 }
    """
    sim = Simulation(load_scene(write_scene(text)))
    with pytest.raises(SimulationError, match="particle set 'jet'.*left the domain box"):
        sim.run(progress=False)


LONG = [
    "--set",
    "run.end_time=100.0",
    "--set",
    "run.output_every_steps=20",
    "--set",
    "run.progress=false",
    "--set",
    "run.history_every_steps=2",
]


def _start(scene, out):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "quanta.cli", "run", str(scene), "-o", str(out)] + LONG,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def _wait_frames(out, n, proc, timeout=120):
    t0 = time.time()
    while time.time() - t0 < timeout:
        assert proc.poll() is None, proc.communicate()
        try:
            with h5py.File(out, "r", swmr=True) as f:  # complete frames: a flush half done may show `times` first
                if complete_frames(f, list(f["sets"].keys())) >= n:
                    return
        except (OSError, KeyError):
            pass
        time.sleep(0.2)
    raise AssertionError("no frames appeared")


@contextlib.contextmanager
def _running(scene, out, frames):
    """A run of ``scene`` in its own process, once it has written ``frames`` frames; killed (-9) on leaving."""
    proc = _start(scene, out)
    try:
        _wait_frames(out, frames, proc)
        yield proc
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()


def test_kill_9_keeps_every_frame_written(channel_toml, write_scene, tmp_path):
    scene = write_scene(channel_toml)
    out = tmp_path / "killed.h5"
    with _running(scene, out, 4):
        pass
    run = quanta.load(out)  # reads the file as the killed writer left it
    k = len(run)
    assert k >= 4
    for i in range(k):
        fr = run.frame(i)
        assert fr["water"]["x"].shape == (80, 2) and np.all(np.isfinite(fr["water"]["v"]))
    assert np.all(np.diff(run.times) > 0)
    # HDF5 still marks the file as open for writing; `quanta repair` makes it plain (for ParaView)
    result = CliRunner().invoke(main, ["repair", str(out)])
    assert result.exit_code == 0, result.output
    with h5py.File(out, "r") as f:
        assert f["times"].shape[0] == k
    assert len(quanta.load(out)) == k
    # the history rows flushed with the frames survive the kill and the repair
    h = quanta.load(out).history
    assert h["step"][-1] >= run.steps[k - 1] - 2 and np.all(np.diff(h["step"]) == 2)
    assert h["water.mass"][0] == pytest.approx(h["water.mass"][-1])


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=lambda s: signal.Signals(s).name)
def test_ctrl_c_sigterm_and_sighup_stop_cleanly(sig, channel_toml, write_scene, tmp_path):
    scene = write_scene(channel_toml)
    out = tmp_path / "interrupted.h5"
    proc = _start(scene, out)
    _wait_frames(out, 2, proc)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, (stdout, stderr)  # 130, 143, 129
    assert "Traceback" not in stderr
    assert "interrupted" in stdout
    with h5py.File(out, "r") as f:  # closed cleanly: opens without SWMR
        assert f["frame_kind"][-1] == 2
    run = quanta.load(out)
    assert run.events[-1].startswith("interrupted") and run.events[-1].endswith(f"by {signal.Signals(sig).name}")


def test_repair_refuses_a_file_whose_run_is_still_going(channel_toml, write_scene, tmp_path):
    # it used to report "12 complete frames kept" and the run's later frames were lost
    scene = write_scene(channel_toml)
    out = tmp_path / "live.h5"
    with _running(scene, out, 2) as proc:
        result = CliRunner().invoke(main, ["repair", str(out)])
        assert result.exit_code == 2 and "still going" in result.output and str(proc.pid) in result.output
    result = CliRunner().invoke(main, ["repair", str(out)])  # its writer gone: repaired
    assert result.exit_code == 0, result.output
