"""Every compiled scalar formula of :mod:`tapgrowth.physics` against its array form.

The scalar ``NAME_scalar`` is what the growth and dynamics kernels call; ``NAME`` (the public
array function) is derived from it.  The test walks ``physics.__all__``, so a new ``*_scalar``
is picked up automatically (and fails here until its arguments have a strategy below).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from tapgrowth import physics
from tapgrowth.errors import DomainError

# the physical domain of each argument name, SI
_ARGS: dict[str, st.SearchStrategy[float]] = {
    "amplitude": st.floats(0.1e-9, 100e-9),
    "z": st.floats(-20e-9, 20e-9),
    "free_amplitude": st.floats(1e-9, 100e-9),
    "cutoff": st.floats(0.1e-9, 10e-9),
    "offset": st.floats(0.0, 5e-9),
    "hamaker_constant": st.floats(1e-21, 1e-18),
    "tip_radius": st.floats(1e-9, 100e-9),
    "contact_distance": st.floats(0.1e-9, 1e-9),
    "height": st.floats(-5e-9, 50e-9),
    "diameter": st.floats(1e-9, 200e-9),
    "distance": st.floats(0.05e-9, 50e-9),
    "t": st.floats(-1e-3, 1e-2),
    "angular_frequency": st.floats(1e3, 1e8),
    "indentation": st.floats(-1e-9, 5e-9),
    "effective_modulus": st.floats(1e6, 1e11),
    "drive_amplitude": st.floats(1e-12, 1e-8),
    "drive_angular_frequency": st.floats(1e3, 1e8),
    "resonance_angular_frequency": st.floats(1e3, 1e8),
    "damping_rate": st.floats(1.0, 1e6),
    "compliance": st.floats(1e-3, 1e2),
    "glassy_compliance": st.floats(1e-3, 1e2),
    "equilibrium_compliance": st.floats(1e-3, 1e2),
    "relaxation_time": st.floats(1e-8, 1.0),
    "j0_fext": st.floats(1e-10, 1e-7),
    "residence_fraction": st.floats(0.0, 1.0),
    "contact_radius": st.floats(0.0, 50e-9),
    "work_of_adhesion": st.floats(0.0, 1.0),
}

_PAIRS = [
    (name, getattr(physics, name), getattr(physics, name.removesuffix("_scalar")))
    for name in physics.__all__
    if name.endswith("_scalar")
]


def test_every_scalar_has_an_array_form() -> None:
    assert len(_PAIRS) >= 5
    for name, scalar, array in _PAIRS:
        assert callable(scalar) and callable(array), name


@pytest.mark.parametrize(("name", "scalar", "array"), _PAIRS, ids=[p[0] for p in _PAIRS])
@settings(deadline=None, max_examples=60)
@given(data=st.data())
def test_scalar_form_equals_array_form(
    name: str, scalar: Any, array: Callable[..., Any], data: st.DataObject
) -> None:
    # @given on the parametrized test itself: hypothesis's pytest plugin then keys its example
    # database by the test id, so a failing example of one pair is not replayed on the others
    # (an inner @given function has the same source, hence the same key, for every pair).
    params = list(inspect.signature(scalar.py_func).parameters)
    missing = [p for p in params if p not in _ARGS]
    assert not missing, f"{name}: add a strategy for {missing}"
    rows = data.draw(st.lists(st.tuples(*(_ARGS[p] for p in params)), min_size=1, max_size=6))
    cols = list(zip(*rows, strict=True))
    first = np.array(cols[0])
    for k in range(len(rows)):  # the other arguments are scalars in the array API
        others = [c[k] for c in cols[1:]]
        try:
            vec = array(first, *others)
        except DomainError:  # outside the array form's domain (it refuses, the scalar clips)
            assume(False)
        want = [scalar(float(x), *others) for x in first]
        np.testing.assert_array_equal(np.asarray(vec, dtype=float), want)


@pytest.mark.parametrize(("name", "scalar", "array"), _PAIRS, ids=[p[0] for p in _PAIRS])
def test_scalar_and_array_forms_at_the_ends_of_their_domain(
    name: str, scalar: Any, array: Callable[..., Any]
) -> None:
    """Every combination of the ends of each argument's range (and the smallest subnormals, 0
    and −0 where inside it), with warnings as errors: hypothesis reaches these corners only
    now and then.  The Derjaguin factor overflowed there (R_p = Φ²/(8h) for h = 5e-324)."""
    import itertools
    import warnings

    def corners(name: str) -> list[float]:
        s = repr(_ARGS[name])
        lo = float(s.split("min_value=")[1].split(",")[0])
        hi = float(s.split("max_value=")[1].split(")")[0])
        c = {lo, hi, 0.5 * (lo + hi)}
        c |= {v for v in (0.0, -0.0, 5e-324, -5e-324, 1e-320) if lo <= v <= hi}
        return sorted(c)

    params = list(inspect.signature(scalar.py_func).parameters)
    first = np.array(corners(params[0]))
    for others in itertools.product(*(corners(p) for p in params[1:])):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                vec = array(first, *others)
            except DomainError:
                continue
        want = [scalar(float(x), *others) for x in first]
        np.testing.assert_array_equal(np.asarray(vec, dtype=float), want)
        assert not np.isnan(want).any(), (name, others)


# The kernels' spellings of a formula that are not paired with an array form of their own (their
# arguments are the caller's prescaled coefficients): each is checked below against the SI scalar
# of ``physics.__all__`` it stands for.
_KERNEL_FORMS = {
    "vdw_force_prescaled_scalar",
    "vdw_force_derivative_prescaled_scalar",
    "hertz_force_prescaled_scalar",
    "jkr_adhesion_prescaled_scalar",
    "jkr_load_prescaled_scalar",
    "jkr_indentation_prescaled_scalar",
}


def test_every_compiled_scalar_is_exported_or_a_kernel_form() -> None:
    import tapgrowth.physics.forces
    import tapgrowth.physics.oscillator
    import tapgrowth.physics.residence
    import tapgrowth.physics.rheology

    defined = {
        name
        for mod in (
            tapgrowth.physics.forces,
            tapgrowth.physics.oscillator,
            tapgrowth.physics.residence,
            tapgrowth.physics.rheology,
        )
        for name in mod.__all__
        if name.endswith("_scalar")
    }
    assert defined == {p[0] for p in _PAIRS} | _KERNEL_FORMS


_REL = 1e-15
# Below the smallest normal double a result carries fewer than 53 bits, so a relative bound
# cannot hold there (hypothesis found delta = 1.2e-214 giving a force of 4e-319); one normal
# "tiny" of absolute slack covers the subnormal range and nothing else.
_TINY = float(np.finfo(float).tiny)


@settings(deadline=None, max_examples=200)
@given(d=_ARGS["distance"], h=_ARGS["hamaker_constant"], r=_ARGS["tip_radius"])
def test_vdw_prescaled_form_agrees_with_eq4(d: float, h: float, r: float) -> None:
    """c/d² with the prescaled c = HR/6 (the time-domain law) against H R/(6 d²): they round in
    another order, so they agree to 1e-15, not to the bit; with c = HR and divisor 6 the form is
    Eq. 4's SI scalar exactly."""
    from tapgrowth.physics.forces import vdw_force_prescaled_scalar

    want = physics.vdw_force_scalar(d, h, r)
    assert vdw_force_prescaled_scalar(d, h * r, 6.0) == want
    assert abs(vdw_force_prescaled_scalar(d, h * r / 6.0, 1.0) - want) <= _REL * want + _TINY


@settings(deadline=None, max_examples=100)
@given(d=_ARGS["distance"], h=_ARGS["hamaker_constant"], r=_ARGS["tip_radius"])
def test_vdw_derivative_is_the_derivative_of_eq4(d: float, h: float, r: float) -> None:
    """Against a central difference of Eq. 4 (relative step 1e-5: truncation ~1e-10)."""
    from tapgrowth.physics.forces import vdw_force_derivative_prescaled_scalar

    eps = 1e-5 * d
    fd = (physics.vdw_force_scalar(d + eps, h, r) - physics.vdw_force_scalar(d - eps, h, r)) / (
        2.0 * eps
    )
    got = vdw_force_derivative_prescaled_scalar(d, h * r / 6.0, 1.0)
    assert got < 0.0
    assert got == pytest.approx(fd, rel=1e-8)


@settings(deadline=None, max_examples=200)
@example(delta=1.2052265127395197e-214, e=1e6, r=5.960464477539063e-08, a0=1e-10)  # subnormal
@given(
    delta=st.floats(0.0, 5e-9),
    e=_ARGS["effective_modulus"],
    r=_ARGS["tip_radius"],
    a0=_ARGS["contact_distance"],
)
def test_hertz_kernel_form_agrees_with_dmt(delta: float, e: float, r: float, a0: float) -> None:
    """(c δ)√δ (the time-domain law) against the DMT scalar's c δ**1.5 with no adhesion (H = 0
    makes the adhesion exactly 0): two roundings apart, within 1e-15."""
    from tapgrowth.physics.forces import hertz_force_prescaled_scalar

    want = physics.dmt_contact_force_scalar(delta, e, r, 0.0, a0)
    got = hertz_force_prescaled_scalar(delta, 4.0 / 3.0 * e * np.sqrt(r))
    assert abs(got - want) <= _REL * want + _TINY


@settings(deadline=None, max_examples=200)
@given(af=_ARGS["free_amplitude"], j0=_ARGS["j0_fext"], dc=_ARGS["cutoff"])
def test_linear_static_height_is_j0fext_times_eq15(af: float, j0: float, dc: float) -> None:
    """P = J0 F_ext (1/π) sqrt(2 d_c/A_f) against J0 F_ext times Eq. 15 at z = 0 (another
    rounding order, see linear_static_height_scalar): within 1e-15."""
    want = j0 * physics.residence_fraction_linear_scalar(0.0, af, dc)
    assert abs(physics.linear_static_height_scalar(af, j0, dc) - want) <= _REL * want + _TINY


@settings(deadline=None, max_examples=100)
@given(
    d=st.floats(0.0, 5e-9),
    e=_ARGS["effective_modulus"],
    r=_ARGS["tip_radius"],
    h=_ARGS["hamaker_constant"],
    a0=_ARGS["contact_distance"],
)
def test_time_domain_law_agrees_with_eq4_and_dmt(
    d: float, e: float, r: float, h: float, a0: float
) -> None:
    """The compiled law of the time-domain simulator (SI) against Eq. 4 outside contact and
    the DMT force inside, within 1e-15 of the largest term."""
    from tapgrowth.dynamics.forces import tip_sample_force
    from tapgrowth.dynamics.params import ContactModel
    from tapgrowth.params import Tip

    tip = Tip(hamaker_constant=h, tip_radius=r, contact_distance=a0)
    got = float(tip_sample_force(d + 1e-13, ContactModel(effective_modulus=e), tip))
    gap = d + 1e-13
    if gap > a0:
        want = -physics.vdw_force_scalar(gap, h, r)
        scale = abs(want)
    else:
        want = physics.dmt_contact_force_scalar(a0 - gap, e, r, h, a0)
        scale = physics.vdw_force_scalar(a0, h, r) + physics.dmt_contact_force_scalar(
            a0 - gap, e, r, 0.0, a0
        )
    assert abs(got - want) <= 4 * _REL * scale + _TINY
