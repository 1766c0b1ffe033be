"""Per-scene specialisation of the hot loops.

A phase plugin writes the source of a small module that calls the chosen
components' ``@njit`` scalar functions from fused loops.  :func:`compile_module`
stores it under a name keyed by a hash of that source, the sources of every module
it imports from, and the versions of quanta, numba and numpy, then imports it
normally.  numba's on-disk cache (``cache=True``) then works per file: a changed
component changes the hash, hence the file, so a stale cache is never used
(passing jitted functions as arguments would not be cached across processes, and
numba's own cache does not see changes in imported functions).
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
from pathlib import Path
from types import ModuleType

_loaded: dict[str, ModuleType] = {}


def _cache_root() -> Path:
    root = os.environ.get("QUANTA_CACHE_DIR")
    return Path(root) if root else Path.home() / ".cache" / "quanta" / "jit"


def cache_dir() -> Path:
    """Where generated modules live: ``$QUANTA_CACHE_DIR`` or ``~/.cache/quanta/jit``."""
    path = _cache_root()
    path.mkdir(parents=True, exist_ok=True)
    return path


def numba_cache_dir() -> Path:
    """Where numba's on-disk cache goes unless ``NUMBA_CACHE_DIR`` is set: ``numba/`` in
    :func:`cache_dir` (``~/.cache/quanta/jit/numba`` by default)."""
    return _cache_root().absolute() / "numba"


def default_numba_cache_dir() -> None:
    """Set ``NUMBA_CACHE_DIR`` to :func:`numba_cache_dir` unless the user has set it (to anything).

    Run by ``quanta/__init__.py`` before anything in quanta or its plugins imports numba, which
    reads the variable when first imported. Without it numba writes its ``*.nbi`` / ``*.nbc``
    files into ``__pycache__`` beside each source file, i.e. into an installed package's
    folders in site-packages; pip does not remove those on uninstall, and the leftover
    ``quanta/__pycache__`` then shadows an editable install as an empty namespace package.
    """
    if "NUMBA_CACHE_DIR" in os.environ:
        return
    try:
        path = numba_cache_dir()
    except RuntimeError:  # no home directory: leave numba's own default
        return
    os.environ["NUMBA_CACHE_DIR"] = str(path)
    config = sys.modules.get("numba.core.config")
    if config is not None:  # numba was imported first: have it read the environment again
        config.reload_config()


def _versions() -> str:
    import numba
    import numpy

    from . import __version__

    return f"quanta={__version__};numba={numba.__version__};numpy={numpy.__version__};py={sys.version_info[:3]}"


def source_key(objects) -> str:
    """A digest of the source files defining ``objects`` (modules, classes, functions)."""
    h = hashlib.sha256()
    seen = set()
    for obj in objects:
        mod = inspect.getmodule(obj) or obj
        path = getattr(mod, "__file__", None)
        if path and path not in seen:
            seen.add(path)
            h.update(Path(path).read_bytes())
    return h.hexdigest()


def compile_module(source: str, depends_on=(), prefix: str = "quanta_gen") -> ModuleType:
    """Write ``source`` to the cache (once) and import it; returns the module."""
    digest = hashlib.sha256((source + source_key(depends_on) + _versions()).encode()).hexdigest()[:20]
    name = f"{prefix}_{digest}"
    if name in _loaded:
        return _loaded[name]
    path = cache_dir() / f"{name}.py"
    if not path.exists():
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(source)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _loaded[name] = module
    return module


# -- parallel loops compiled in the background ------------------------------------------------------
#
# numba's parallel loops cost most of a cold start: a generated SPH pass compiles in 1.5-2 s with
# ``parallel=True`` and in 0.5-0.8 s without (the parfor lowering builds and optimises a gufunc around
# the body).  A scene whose parallel loops are not yet in the cache therefore takes its first steps with
# a serial copy of the same source, while another process compiles the parallel module for the argument
# types the serial one was called with; the run switches when that process is done.  The serial and
# parallel loops give the same bits (no loop sums across particles; ``tests/core/test_serial_start.py``), so the
# switch, wherever it falls, changes nothing in the results.

#: how :class:`Loops` compile: ``auto`` (serial first, the parallel loops compiled in the background
#: when not in the cache), ``parallel`` (compiled in the process, before the first step), ``serial``
LOOPS_MODES = ("auto", "parallel", "serial")
_mode_override: list[str | None] = [None]


def loops_mode() -> str:
    """The mode :class:`Loops` compile in: :func:`loops_mode_set`'s, else ``$QUANTA_LOOPS``, else auto."""
    from .errors import QuantaError

    mode = _mode_override[0] or os.environ.get("QUANTA_LOOPS", "auto")
    if mode not in LOOPS_MODES:
        raise QuantaError(f"QUANTA_LOOPS={mode!r}: use one of {', '.join(LOOPS_MODES)}")
    return mode


class loops_mode_set:
    """``with loops_mode_set("parallel"): ...``: the mode for the :class:`Loops` made inside (benchmarks,
    which must time the parallel loops from their first step, and tests)."""

    def __init__(self, mode: str):
        if mode not in LOOPS_MODES:
            raise ValueError(f"loops mode {mode!r}: use one of {LOOPS_MODES}")
        self.mode = mode

    def __enter__(self):
        self._old = _mode_override[0]
        _mode_override[0] = self.mode
        return self

    def __exit__(self, *exc):
        _mode_override[0] = self._old


def serial_source(source: str) -> str:
    """``source`` with its ``parallel=True`` loops compiled serially (``prange`` is then ``range``) and under the
    error model numba compiles a parallel loop's body with (``numpy``, numba/parfors/parfor_lowering.py): a
    division by zero gives inf or nan as in the parallel loops, where the default (``python``) raises, and no
    test of each divisor. The cantilever's 21 183 steps (1 224 discs) on the bonded solid's serial kernels: 10.9 s
    with the default, 3.5 s with this one; its force pass in parallel form on one thread: 2.6 s."""
    return source.replace("parallel=True", 'parallel=False, error_model="numpy"')


def _marker(module: ModuleType) -> Path:
    """The file saying that ``module``'s parallel loops were compiled into the cache by a background process."""
    path = Path(getattr(module, "__file__", "") or module.__name__)
    stamp = f"{path.stat().st_mtime_ns}" if path.exists() else "0"
    return _cache_root() / f"{module.__name__}.{stamp}.parallel-ready"


class Loops:
    """The compiled loops of one module, as its parallel form and a serial copy; ``module`` is the one to
    call.  ``parallel``: the module itself; ``serial``: a function returning its serial copy (made only
    when needed).  In mode ``auto`` the serial copy is used until :class:`Background` has compiled the
    parallel loops in another process, unless an earlier run did that already."""

    def __init__(self, parallel: ModuleType, serial):
        self.parallel = parallel
        self._serial = serial
        mode = loops_mode()
        #: run serially until :class:`Background` has the parallel loops compiled
        self.pending = mode == "auto" and not _marker(parallel).exists()
        self.module = serial() if self.pending or mode == "serial" else parallel

    @classmethod
    def generated(cls, source: str, depends_on=(), prefix: str = "quanta_gen") -> Loops:
        """:func:`compile_module` of ``source``, and of its serial copy when that is used."""
        parallel = compile_module(source, depends_on, prefix)
        return cls(parallel, lambda: compile_module(serial_source(source), depends_on, prefix + "_serial"))

    @property
    def serial(self) -> bool:
        return self.module is not self.parallel

    def signatures(self) -> list[tuple[str, tuple]]:
        """(function name, argument types) of every compiled loop the serial copy has been called with."""
        from numba.core.registry import CPUDispatcher

        own = self.module.__name__  # not the compiled functions it imports (cached by their own modules)
        return [
            (name, tuple(sig))
            for name, f in vars(self.module).items()
            if isinstance(f, CPUDispatcher) and f.py_func.__module__ == own
            for sig in f.signatures
        ]

    def switch(self) -> None:
        self.module = self.parallel
        self.pending = False


def _module_source(module: ModuleType) -> tuple[str, str | None]:
    """(name, file) a fresh process imports ``module`` by: generated modules by their file."""
    name = module.__name__
    return name, (module.__file__ if name in _loaded else None)


class Background:
    """One process compiling the parallel loops of the pending ones of ``loops`` (those running serially
    until then), for the argument types their serial copies were called with; :meth:`poll` switches them
    when it is done, :meth:`stop` ends it (a run that ends first leaves the parallel loops to a later run)."""

    def __init__(self, loops=()):
        self.proc = None
        self.loops: list[Loops] = [lp for lp in loops if lp.pending]
        self.started = None
        self._dir = None

    def start(self) -> str | None:
        """Start the process if any loops run serially and have been called; returns a note, or None."""
        import pickle
        import subprocess
        import time

        jobs, called = [], []
        for lp in self.loops:
            sigs = lp.signatures()
            if sigs:  # (loops never called stay serial)
                called.append(lp)
                jobs.append((*_module_source(lp.parallel), sigs, str(_marker(lp.parallel))))
        self.loops = called
        if not jobs:
            return None
        self._dir = tempfile.mkdtemp(prefix="quanta-compile-")
        job = os.path.join(self._dir, "job.pkl")
        with open(job, "wb") as fh:
            pickle.dump(jobs, fh)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
        self._log = open(os.path.join(self._dir, "log.txt"), "w+")
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-c",
                "import sys; from quanta.compile import _compile_jobs; _compile_jobs(sys.argv[1], int(sys.argv[2]))",
                job,
                str(os.getpid()),
            ],
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
        )
        self.started = time.perf_counter()
        n = sum(len(j[2]) for j in jobs)
        return f"compiling {n} parallel loops in a background process (the first steps run serially)"

    def poll(self) -> str | None:
        """Switch to the parallel loops if the process has finished; returns a note when it has."""
        import time

        if self.proc is None or self.proc.poll() is None:
            return None
        rc, self.proc = self.proc.returncode, None
        took = time.perf_counter() - self.started
        if rc == 0:
            for lp in self.loops:
                lp.switch()
            note = f"parallel loops compiled in the background in {took:.1f} s: switched to them"
        else:
            self._log.seek(0)
            tail = self._log.read().strip().splitlines()[-1:] or [f"exit {rc}"]
            note = f"the background compile of the parallel loops failed ({tail[0]}): the run goes on serially"
        self._cleanup()
        return note

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.proc = None
        self._cleanup()

    def _cleanup(self):
        import shutil

        if self._dir is not None:
            self._log.close()
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None


def _die_with(parent: int) -> None:
    """End this process when ``parent`` ends, even by ``kill -9`` (Linux: the kernel's parent-death signal;
    elsewhere :func:`_compile_jobs` looks before each loop)."""
    import signal

    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # it ended before the signal was asked for
        os._exit(1)


def _compile_jobs(job: str, parent: int) -> None:
    """The background process: compile each listed loop for its argument types into numba's cache, then
    write the module's marker; it ends with the run that started it."""
    import pickle

    _die_with(parent)
    with open(job, "rb") as fh:
        jobs = pickle.load(fh)
    for name, path, sigs, marker in jobs:
        if path is None:
            module = importlib.import_module(name)
        else:
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            spec.loader.exec_module(module)
        for fname, sig in sigs:
            if os.getppid() != parent:
                os._exit(1)
            getattr(module, fname).compile(sig)
        os.makedirs(os.path.dirname(marker), exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(marker), suffix=".tmp")
        os.close(fd)
        os.replace(tmp, marker)
