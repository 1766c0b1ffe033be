"""Example third-party plugin for quanta: a Kolmogorov body force."""
