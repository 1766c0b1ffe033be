"""Public conformance checks for components, ours and third parties'.

Each role has a module of checks (``quanta.testing.kernels``, ``quanta.testing.eos``,
...) that take a component and raise ``AssertionError`` with a readable message when
it misbehaves.  quanta's own test suite runs them over every registered component;
a plugin author runs them on theirs (see ``docs/plugin-authors.md``)::

    from quanta.testing import kernels
    kernels.check_all(MyKernel())
"""
from types import SimpleNamespace

from . import bpm, density, energy, eos, kernels, misc, pressure, viscosity, walls

#: every role and the suite that checks its components: ``SUITES[role].check_all(component)``
SUITES = {
    "kernel": kernels,
    "eos": eos,
    "density": density,
    "pressure_gradient": pressure,
    "density_diffusion": SimpleNamespace(check_all=density.check_diffusion),
    "smoothing_length": SimpleNamespace(check_all=density.check_smoothing_length),
    "viscosity": viscosity,
    "velocity_correction": SimpleNamespace(check_all=viscosity.check_velocity_correction),
    "shifting": SimpleNamespace(check_all=viscosity.check_shifting),
    "wall": walls,
    "energy": SimpleNamespace(check_all=energy.check_energy_conserved),
    "heat": SimpleNamespace(check_all=energy.check_heat),
    "body_force": SimpleNamespace(check_all=misc.check_body_force),
    "boundary": SimpleNamespace(check_all=misc.check_boundary),
    "phase": SimpleNamespace(check_all=misc.check_phase),
    "bond": SimpleNamespace(check_all=bpm.check_bond),
    "contact": SimpleNamespace(check_all=bpm.check_contact),
    "damping": SimpleNamespace(check_all=bpm.check_damping),
    "genesis": SimpleNamespace(check_all=bpm.check_genesis),
    "bond_radius": SimpleNamespace(check_all=bpm.check_bond_radius),
    "bond_stiffness": SimpleNamespace(check_all=bpm.check_bond_stiffness),
}

__all__ = ["SUITES", "bpm", "kernels", "eos", "density", "pressure", "energy", "viscosity", "walls", "misc"]
