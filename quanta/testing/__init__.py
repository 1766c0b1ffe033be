"""Public conformance checks for components, ours and third parties'.

Each role has a module of checks (``quanta.testing.kernels``, ``quanta.testing.eos``,
...) that take a component and raise ``AssertionError`` with a readable message when
it misbehaves.  quanta's own test suite runs them over every registered component;
a plugin author runs them on theirs (see ``docs/plugin-authors.md``)::

    from quanta.testing import kernels
    kernels.check_all(MyKernel())
"""
from . import eos, kernels

#: the roles that have a conformance suite, and the module that checks them
SUITES = {"kernel": kernels, "eos": eos}

__all__ = ["SUITES", "kernels", "eos"]
