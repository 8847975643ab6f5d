"""The formulas that other modules once wrote again are now the compiled scalars of
:mod:`tapgrowth.physics`, to the bit: Eq. 4 at the contact distance (``Tip.force_at_contact``),
the cylinder's compliance factor 1 + h/Φ of Sec. IV (the growth models' source) and the JKR
load and indentation (the time-domain law, :func:`tapgrowth.dynamics.forces.jkr_contact`).
The JKR scalars are also checked against an independent spelling (E* instead of K, Maugis'
form) and sympy's pull-off force."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import example, given, settings
from hypothesis import strategies as st

from tapgrowth import physics
from tapgrowth.dynamics.forces import (
    force_coefficients,
    jkr_contact,
    tip_force,
    tip_sample_force,
)
from tapgrowth.dynamics.params import LAW_JKR, ContactModel
from tapgrowth.errors import DomainError
from tapgrowth.growth.source import SP_GAIN, evaluate_source, pack_source
from tapgrowth.params import Tip
from tapgrowth.physics.forces import (
    jkr_adhesion_prescaled_scalar,
    jkr_indentation_prescaled_scalar,
    jkr_load_prescaled_scalar,
)

_H = st.floats(1e-21, 1e-17)
_R = st.floats(1e-9, 1e-3)
_A0 = st.floats(1e-11, 10e-9)


@settings(deadline=None, max_examples=200)
# a0**2 (libm pow) and a0*a0 differ in the last bit here: the former spelling fails
@example(h=5e-20, r=10e-9, a0=9.098366503204182e-10)
@given(h=_H, r=_R, a0=_A0)
def test_force_at_contact_is_eq4_at_a0_to_the_bit(h: float, r: float, a0: float) -> None:
    tip = Tip(hamaker_constant=h, tip_radius=r, contact_distance=a0)
    want = physics.vdw_force_scalar(a0, h, r)
    assert tip.force_at_contact == want
    assert tip.force_at_contact == float(physics.vdw_force(a0, h, r))
    assert type(tip.force_at_contact) is float
    assert tip.compliance_from_product(15e-9) == 15e-9 / want


def test_force_at_contact_is_the_papers_3_nN() -> None:
    """H = 5e-20 J, R = 10 nm, a0 = 0.165 nm: HR/(6 a0²) = 3.06 nN (Sec. III.A)."""
    assert Tip().force_at_contact == pytest.approx(5e-20 * 10e-9 / (6 * 0.165e-9**2), rel=1e-15)
    assert Tip().force_at_contact == pytest.approx(3.06e-9, abs=0.005e-9)


@settings(deadline=None, max_examples=200)
@given(
    h=st.floats(0.0, 60e-9),
    z=st.floats(-10e-9, 8e-9),
    phi=st.floats(1e-9, 200e-9),
    mode=st.sampled_from([0, 1, 2]),
    cont=st.sampled_from([0, 1]),
)
def test_source_cylinder_gain_is_the_physics_scalar(
    h: float, z: float, phi: float, mode: int, cont: int
) -> None:
    """The source with the cylinder on equals the source's gain times
    :func:`physics.cylinder_compliance_factor_scalar`, then times the residence (or the cycle
    average), in the kernel's order, to the bit; with it off, the bare gain."""
    gain = 15e-9 if mode != 1 else 4.9
    args = (10e-9, 3e-9, 0.165e-9, 5e-20 * 10e-9, gain)
    amp, res, src, col = evaluate_source(
        z, h, pack_source(*args, cylinder_diameter=phi), mode, cont
    )
    amp0, res0, src0, col0 = evaluate_source(z, h, pack_source(*args), mode, cont)
    assert (amp, res, col) == (amp0, res0, col0)
    if mode == 1:  # the exact force: src = (J0 · factor) · <F>
        favg = src0 / gain
        want = gain * physics.cylinder_compliance_factor_scalar(h, phi) * favg
        assert src == pytest.approx(want, rel=1e-15, abs=0.0)
    elif res == 0.0:
        assert src == src0 == 0.0
    else:
        assert src == gain * physics.cylinder_compliance_factor_scalar(h, phi) * res
        assert src0 == pack_source(*args)[SP_GAIN] * res


def test_cylinder_factor_against_the_series_compliances() -> None:
    """1/(GΦ) + h/(GΦ²) over 1/(GΦ) (the contact and the column in series, Sec. IV), and the
    array form refuses a diameter that is not positive."""
    g, phi = 3e7, 20e-9
    h = np.linspace(0.0, 80e-9, 9)
    series = (1.0 / (g * phi) + h / (g * phi**2)) * (g * phi)
    np.testing.assert_allclose(physics.cylinder_compliance_factor(h, phi), series, rtol=1e-15)
    assert physics.cylinder_compliance_factor_scalar(phi, phi) == 2.0
    with pytest.raises(DomainError, match="diameter"):
        physics.cylinder_compliance_factor(h, 0.0)


_E = st.floats(1e6, 1e11)
# none or a physical work of adhesion (a subnormal W, or a subnormal a³, carries fewer bits
# than either spelling's result: no relative bound holds there)
_W = st.one_of(st.just(0.0), st.floats(1e-6, 1.0))
_A = st.one_of(st.just(0.0), st.floats(1e-15, 50e-9))
_RADIUS = st.floats(1e-9, 100e-9)


@settings(deadline=None, max_examples=200)
@given(a=_A, e=_E, r=_RADIUS, w=_W)
def test_jkr_scalars_against_the_e_star_form(a: float, e: float, r: float, w: float) -> None:
    """F = 4E*a³/(3R) − sqrt(8πWE*a³), δ = a²/R − sqrt(2πWa/E*) (the E* form of Maugis'
    Eqs. 4.147-4.148, written independently of K = 4E*/3) against the SI scalars."""
    # a^{3/2} as a·√a: a³ of a tiny radius would be subnormal (fewer bits than the scalar's)
    hertz = 4.0 * e / (3.0 * r) * a * a * a
    adhesion = math.sqrt(8.0 * math.pi * w * e) * a * math.sqrt(a)
    f = hertz - adhesion
    d = a * a / r - math.sqrt(2.0 * math.pi * w / e) * math.sqrt(a)
    scale_f = hertz + adhesion
    scale_d = a * a / r + math.sqrt(2.0 * math.pi * w / e) * math.sqrt(a)
    assert abs(physics.jkr_load_scalar(a, e, r, w) - f) <= 4e-15 * scale_f + 1e-300
    assert abs(physics.jkr_indentation_scalar(a, e, r, w) - d) <= 4e-15 * scale_d + 1e-300


def test_jkr_pull_off_is_the_minimum_of_the_load() -> None:
    """sympy: dF/da = 0 at a³ = (3/2)πWR²/K, F = −(3/2)πWR there (the JKR pull-off force)."""
    a, k, w, r = sp.symbols("a K W R", positive=True)
    load = k * a**3 / r - sp.sqrt(6 * sp.pi * w * k * a**3)
    (amin,) = sp.solve(sp.diff(load, a), a)
    assert sp.simplify(load.subs(a, amin) + sp.Rational(3, 2) * sp.pi * w * r) == 0
    e, wv, rv = 1e9, 0.05, 10e-9
    kv = 4.0 / 3.0 * e
    a_num = float(amin.subs({k: kv, w: wv, r: rv}))
    assert physics.jkr_load_scalar(a_num, e, rv, wv) == pytest.approx(
        -1.5 * math.pi * wv * rv, rel=1e-13
    )


@settings(deadline=None, max_examples=100)
@given(a=st.floats(0.0, 50e-9), e=_E, r=_RADIUS, w=_W)
def test_jkr_kernel_forms_are_the_si_scalars(a: float, e: float, r: float, w: float) -> None:
    """The SI scalars are the kernel forms with k = K/R, c = sqrt(6πWK), c₃R: to the bit, and
    the load's attractive part is its adhesion term."""
    k = 4.0 / 3.0 * e
    c2 = math.sqrt(6.0 * math.pi * w * k)
    cr = 2.0 / 3.0 * math.sqrt(6.0 * math.pi * w / k) * r
    assert jkr_load_prescaled_scalar(a, k / r, c2) == physics.jkr_load_scalar(a, e, r, w)
    assert jkr_indentation_prescaled_scalar(a, r, cr) == physics.jkr_indentation_scalar(a, e, r, w)
    assert jkr_load_prescaled_scalar(a, 0.0, c2) == jkr_adhesion_prescaled_scalar(a, c2)


def test_jkr_contact_is_the_physics_array_forms() -> None:
    a = np.linspace(0.0, 20e-9, 41)
    f, d = jkr_contact(a, 1e9, 10e-9, 0.05)
    np.testing.assert_array_equal(f, physics.jkr_load(a, 1e9, 10e-9, 0.05))
    np.testing.assert_array_equal(d, physics.jkr_indentation(a, 1e9, 10e-9, 0.05))
    with pytest.raises(DomainError):
        physics.jkr_load(-1e-9, 1e9, 10e-9, 0.05)


@settings(deadline=None, max_examples=60)
@given(
    a=st.floats(1e-9, 20e-9),
    e=st.floats(1e8, 1e11),
    w=st.floats(0.0, 0.2),
)
def test_time_domain_jkr_law_inverts_the_indentation_scalar(a: float, e: float, w: float) -> None:
    """At the gap d = a0 − δ(a) on the stable branch (a past the branch end), the compiled
    law's force is F(a) of the scalar, within its Newton's tolerance; the law's branch end
    (where the neck breaks) is δ of the scalar at a³ = πWR²/(6K)."""
    tip = Tip()
    c = ContactModel(force_law="jkr", effective_modulus=e, work_of_adhesion=w)
    r, a0 = tip.tip_radius, tip.contact_distance
    k = 4.0 / 3.0 * e
    a_end = (math.pi * w * r * r / (6.0 * k)) ** (1.0 / 3.0)
    p = force_coefficients(c, tip)
    assert p.jkr_dmin == physics.jkr_indentation_scalar(p.jkr_amin, e, r, w)
    assert p.jkr_amin == pytest.approx(a_end, rel=1e-14)
    if a <= 1.01 * a_end:
        return
    delta = physics.jkr_indentation_scalar(a, e, r, w)
    got = float(tip_sample_force(a0 - delta, c, tip, in_contact=True))
    want = physics.jkr_load_scalar(a, e, r, w)
    scale = 4.0 * e * a**3 / (3.0 * r) + math.sqrt(8.0 * math.pi * w * e * a**3)
    assert abs(got - want) <= 1e-9 * scale
    f, fa, *_ = tip_force(LAW_JKR, a0 - delta, p, True, 0, 0)
    assert f == got
    assert fa <= 0.0
