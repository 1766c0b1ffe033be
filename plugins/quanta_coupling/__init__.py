"""quanta's built-in coupling laws between fluids (SPH) and solids (BPM discs)."""

# quanta first, even when this package is imported on its own (numba's cache folder)
import quanta as _quanta  # noqa: E402,F401
