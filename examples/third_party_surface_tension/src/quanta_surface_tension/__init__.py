"""Surface tension between two fluids for quanta's SPH: the continuum surface stress of Hu & Adams (2006)."""
