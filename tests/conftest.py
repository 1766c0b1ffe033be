import os
import textwrap
from pathlib import Path

import pytest

from quanta.registry import Registry

ROOT = Path(__file__).resolve().parents[1]

# The suite steps with the serial copies of the compiled loops (quanta.compile). In mode auto, a test's
# short run would start a process compiling the parallel ones for every new loop variant and kill it when
# the run ends, before it is done: the compile work of the suite twice over, on the same two cores. The
# parallel loops give the serial ones' bits (tests/core/test_serial_start.py, tests/bpm/test_bpm.py), and
# the tests about threads and the compile modes set their mode themselves. QUANTA_LOOPS set in the
# environment runs the suite in another mode. The CPUs go to test files run side by side instead (pytest-xdist:
# pyproject's addopts, pytest_xdist_auto_num_workers below).
os.environ.setdefault("QUANTA_LOOPS", "serial")


def pytest_xdist_auto_num_workers(config):
    """``-n auto`` (pyproject's addopts): a worker per CPU this process may use, at most 8 (each holds its own
    numba and its compiled loops, a few hundred MB). The tests step serially, one CPU a worker."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, 8))


#: a small viscous channel: 8 x 10 water particles between Morris plates, periodic in x
CHANNEL = """
[run]
end_time = 0.05
output_every = 0.01
progress = false

[domain]
box = [[0.0, 0.4e-3], [-0.3e-3, 0.8e-3]]
periodic = ["x"]

[body_force]
acceleration = [2.0e-4, 0.0]

[sph]
kernel = { name = "cubic_spline" }
density = { name = "continuity" }
eos = { name = "linear", c0 = 1.25e-3 }
viscosity = { name = "laminar" }

[[fluid]]
name = "water"
rho0 = 1000.0
nu = 1.0e-6
fill = { rectangle = [[0.0, 0.4e-3], [0.0, 0.5e-3]], spacing = 5.0e-5 }

[[wall]]
name = "bottom"
model = { name = "morris" }
plane = { point = [0.0, 0.0], normal = [0.0, 1.0] }

[[wall]]
name = "top"
model = { name = "morris" }
plane = { point = [0.0, 0.5e-3], normal = [0.0, -1.0] }
"""


@pytest.fixture(scope="session")
def registry():
    return Registry()


@pytest.fixture
def channel_toml():
    return CHANNEL


@pytest.fixture
def write_scene(tmp_path):
    def write(text, name="scene.toml"):
        path = tmp_path / name
        path.write_text(textwrap.dedent(text), encoding="utf-8")
        return path

    return write


def quanta_env():
    env = dict(os.environ)
    env.setdefault("NUMBA_NUM_THREADS", "2")
    return env


def load_example(name):
    """The compare script of ``examples/<name>`` as a module (each under its own name)."""
    import importlib.util
    import sys

    mod_name = f"example_{name}_compare"
    if mod_name in sys.modules:
        return sys.modules[mod_name]
    spec = importlib.util.spec_from_file_location(mod_name, ROOT / "examples" / name / "compare.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[mod_name] = module
    spec.loader.exec_module(module)
    return module


def install_example_package(
    tmp_path, monkeypatch, src, distribution: str, package: str, entry: str, version: str = "0.1.0"
):
    """What `pip install examples/<package>` leaves, without pip: ``src`` importable and a dist-info with
    the ``quanta`` entry point ``entry = <package>.plugin``.  Returns a function that forgets the package's
    modules again (call it on teardown)."""
    import sys

    dist = tmp_path / f"{distribution.replace('-', '_')}-{version}.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {distribution}\nVersion: {version}\n")
    (dist / "entry_points.txt").write_text(f"[quanta]\n{entry} = {package}.plugin\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.syspath_prepend(str(src))

    def forget():
        for mod in [m for m in sys.modules if m.startswith(package)]:
            del sys.modules[mod]

    return forget
