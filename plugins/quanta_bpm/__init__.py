"""quanta's built-in bonded-particle method (BPM): discs, bonds, contacts, damping, genesis."""

# quanta first, even when this package is imported on its own: it points numba's cache
# (NUMBA_CACHE_DIR) out of site-packages before any module here imports numba
import quanta as _quanta  # noqa: E402,F401
