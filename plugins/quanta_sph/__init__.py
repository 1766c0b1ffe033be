"""quanta_sph: weakly compressible SPH for quanta (kernels, density, EOS, viscosity, walls)."""

# quanta first, even when this package is imported on its own: it points numba's cache
# (NUMBA_CACHE_DIR) out of site-packages before any module here imports numba
import quanta as _quanta  # noqa: E402,F401
