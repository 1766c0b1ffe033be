"""quanta_sph: weakly compressible SPH for quanta (kernels, density, EOS, viscosity, walls)."""
