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
