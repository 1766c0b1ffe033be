"""Reference solutions the examples and tests compare quanta with: not a plugin (no entry point, no component),
installed beside them so that an example's compare script can import them.

- :mod:`quanta_reference.exact`: Poiseuille start-up (series), the exact Riemann solution (Toro ch. 4), an SPH
  interpolation of particle values at points;
- :mod:`quanta_reference.cavity_fd`: a stream function-vorticity finite-difference solver of the lid-driven
  cavity, and Ghia et al.'s tables.
- :mod:`quanta_reference.blunt_body`: a finite-volume Euler solver on a body-fitted grid for the supersonic
  flow past a circular cylinder (the bow shock's stand-off from an impulsive start).
"""
