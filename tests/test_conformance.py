"""The public conformance suites, run over every registered component of their roles."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quanta.registry import Registry
from quanta.testing import SUITES
from quanta.testing import eos as eos_suite
from quanta.testing import kernels as kernel_suite

REG = Registry()
ALL = [(e, i) for e in REG.entries() for i in range(len(e.component.examples))]


def test_every_registered_role_has_a_conformance_suite():
    """Fails when a component is registered (ours or a third party's) whose role has no suite."""
    missing = sorted({e.role for e in REG.entries()} - set(SUITES))
    assert not missing, f"roles without a conformance suite in quanta.testing.SUITES: {missing}"


@pytest.mark.parametrize("entry,example", ALL, ids=[f"{e.role}-{e.name}[{i}]" for e, i in ALL])
def test_conformance_suite(entry, example):
    """The role's public suite, over every registered component and each of its example parameter sets."""
    SUITES[entry.role].check_all(entry.component.from_example(example), registry=REG)
KERNELS = [REG.get("kernel", n).from_example() for n in REG.names("kernel")]
EOSES = [(f"{n}[{i}]", REG.get("eos", n).from_example(i)) for n in REG.names("eos")
         for i in range(len(REG.get("eos", n).examples))]


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
@settings(max_examples=40, deadline=None)
@given(frac=st.floats(0, 1), ox=st.floats(0, 1), oy=st.floats(0, 1))
def test_kernel_sums_to_one_on_any_lattice(kernel, frac, ox, oy):
    """A lattice sum of W is 1 to 0.5 % for any shift of the evaluation point, over the
    kernel's declared h/dx range."""
    lo, hi = kernel.h_over_dx_range
    kernel_suite.check_normalised(kernel, lo + frac * (hi - lo), (ox, oy), tol=5e-3)


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
@settings(max_examples=60, deadline=None)
@given(dx=st.floats(-3, 3), dy=st.floats(-3, 3), h=st.floats(0.1, 5))
def test_kernel_compact_and_odd(kernel, dx, dy, h):
    r = float(np.hypot(dx, dy))
    kernel_suite.check_odd_gradient(kernel, dx, dy, h)
    if r >= kernel.support * h:
        assert kernel.W(r, h) == 0.0 and kernel.F(r, h) == 0.0
    else:
        assert kernel.W(r, h) > 0.0


@pytest.mark.parametrize("name,eos", EOSES, ids=[e[0] for e in EOSES])
@settings(max_examples=50, deadline=None)
@given(rho0=st.floats(0.5, 20000.0), ratio=st.floats(0.7, 1.3))
def test_eos_properties(name, eos, rho0, ratio):
    """Reference state at rho0, inverse round trip and c^2 = dp/drho, at any density."""
    eos_suite.check_reference_state(eos, rho0)
    eos_suite.check_round_trip(eos, ratio * rho0, rho0)
    eos_suite.check_sound_speed(eos, ratio * rho0, rho0)


def test_tait_reference_values():
    from quanta_sph.eos import Tait

    eos = Tait(Tait.Params(c0=10.0, gamma=7.0))
    prm = eos.material_params(1000.0)
    assert eos.pressure(1000.0, 0.0, prm) == 0.0
    B = 1000.0 * 100.0 / 7.0
    assert np.isclose(eos.pressure(1010.0, 0.0, prm), B * (1.01**7 - 1))
    assert np.isclose(eos.pressure(1010.0, 0.0, prm), Tait.pressure_ref(1010.0, prm))


def test_linear_absolute_form_is_morris():
    from quanta_sph.eos import Linear

    eos = Linear(Linear.Params(c0=2.0, absolute=True))
    prm = eos.material_params(1000.0)
    assert np.isclose(eos.pressure(1003.0, 0.0, prm), 4.0 * 1003.0)
