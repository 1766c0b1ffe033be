from quanta import hookimpl

from .css import SurfaceStress


@hookimpl
def quanta_components():
    return [SurfaceStress]


@hookimpl
def quanta_conformance():
    """The role this package defines is checked by the SPH plugin's public suite for pair terms."""
    from quanta_sph.testing import pair_terms

    return {"surface_tension": pair_terms}
