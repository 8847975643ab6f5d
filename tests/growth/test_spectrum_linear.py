"""The linearized solution for a creep spectrum: the Laplace route of the Appendix, closed form
per element, against sympy's inverse transform, Eq. A9 and the ODE."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp

from tapgrowth import GrowthParameters
from tapgrowth.growth import a9_height, p_from_j0fext, simulate
from tapgrowth.growth.linear import spectrum_coefficients, spectrum_height
from tapgrowth.materials import CreepSpectrum
from tapgrowth.params import SpectrumPolymer

P0 = GrowthParameters()


def _with(params: GrowthParameters, spectrum: CreepSpectrum | None) -> GrowthParameters:
    pol = SpectrumPolymer(
        **{f.name: getattr(params.polymer, f.name) for f in dataclasses.fields(params.polymer)}
    )
    return dataclasses.replace(params, polymer=dataclasses.replace(pol, spectrum=spectrum))


@pytest.mark.parametrize(
    ("w", "lam", "wg"),
    [
        ((sp.Rational(1, 2), sp.Rational(1, 4)), (1, 10), sp.Rational(1, 4)),
        ((sp.Rational(1, 5), sp.Rational(3, 10), sp.Rational(1, 2)), (sp.Rational(1, 3), 2, 7), 0),
    ],
)
def test_closed_form_is_sympys_inverse_laplace_transform(w, lam, wg) -> None:
    """ĥ(s) = Q(s)(Ps − c v_p)/(s²[1 − cQ(s)]) inverted by sympy (exact rationals), against
    the closed form's roots and residues."""
    s, t = sp.symbols("s t", positive=True)
    P, c, vp = sp.Rational(1), sp.Rational(1, 3), sp.Rational(1, 10)
    q = wg + sum(wi / (1 + li * s) for wi, li in zip(w, lam, strict=True))
    hs = sp.cancel(q * (P * s - c * vp) / (s**2 * (1 - c * q)))
    # the partial fractions of the rational ĥ, each pole inverted (s = 0 double, the others
    # the real roots of 1 − cQ): sympy's own residues
    num, den = sp.Poly(sp.numer(hs), s), sp.Poly(sp.denom(hs), s)
    roots = [r for r in sp.real_roots(den) if r != 0]
    assert len(roots) == len(w) and len(set(roots)) == len(roots)  # simple poles
    h_sym = sp.residue(hs * sp.exp(s * t), s, 0)
    dden = den.diff(s)
    for r in roots:  # the residue at a simple root r of the denominator: N(r)/D'(r)
        h_sym += sp.N(num.eval(r) / dden.eval(r), 40) * sp.exp(sp.N(r, 40) * t)
    af = float(P / (2 * c))  # c = P/(2A_f)
    sol = spectrum_coefficients(1.0, af, float(vp), [float(x) for x in w],
                                [float(x) for x in lam], float(wg))  # fmt: skip
    np.testing.assert_allclose(np.sort(sol.rates), sorted(float(r) for r in roots), rtol=1e-12)
    tt = np.array([0.0, 0.3, 1.0, 4.0, 20.0])
    ref = np.array([float(sp.N(h_sym.subs(t, x), 30)) for x in tt])
    np.testing.assert_allclose(sol.height(tt), ref, rtol=1e-11, atol=1e-13)
    # h(0+) is the glassy jump w_g P/(1 − c w_g)
    assert sol.height(0.0) == pytest.approx(float(wg * P / (1 - c * wg)), abs=1e-13)


def test_symbolic_one_element_is_eq_a9() -> None:
    """For one element the residue formulas give Eq. A9's S_e, β_e and drift, symbolically."""
    P, c, vp, lam = sp.symbols("P c v_p lambda", positive=True)
    beta, beta_e = 1 / lam, (1 - c) / lam
    r = -beta_e
    dq = -lam / (1 + lam * r) ** 2
    residue = -(P * r - c * vp) / (c**2 * r**2 * dq)
    a0 = P / (1 - c) + c * vp * lam / (1 - c) ** 2
    a1 = -c * vp / (1 - c)
    af = P / (2 * c)
    s_e = P * beta / beta_e * (1 + vp / (2 * af * beta_e))  # below Eq. A9
    assert sp.simplify(a0 - s_e) == 0
    assert sp.simplify(residue + s_e) == 0
    assert sp.simplify(a1 + c * beta / beta_e * vp) == 0


def test_symbolic_closed_form_solves_the_element_equations() -> None:
    """Two elements and a glassy part: h = w_g S + h_1 + h_2 with λ_i h_i' + h_i = w_i S,
    S = P + c(h − v_p t), solved by the closed form (the h_i from their own transforms)."""
    s, t = sp.symbols("s t")
    P, c, vp = sp.Rational(2), sp.Rational(1, 4), sp.Rational(3, 10)
    w, lam, wg = (sp.Rational(1, 3), sp.Rational(1, 2)), (sp.Rational(1, 2), 5), sp.Rational(1, 6)
    q = wg + sum(wi / (1 + li * s) for wi, li in zip(w, lam, strict=True))
    hs = q * (P * s - c * vp) / (s**2 * (1 - c * q))
    ss = P / s + c * (hs - vp / s**2)  # the source's transform
    h = sp.inverse_laplace_transform(sp.apart(sp.cancel(hs), s), s, t)
    S = sp.inverse_laplace_transform(sp.apart(sp.cancel(ss), s), s, t)
    parts = [sp.inverse_laplace_transform(sp.apart(sp.cancel(wi / (1 + li * s) * ss), s), s, t)
             for wi, li in zip(w, lam, strict=True)]  # fmt: skip
    for x in (sp.Rational(1, 2), 3):
        for hi, wi, li in zip(parts, w, lam, strict=True):
            res = li * sp.diff(hi, t) + hi - wi * S
            assert abs(float(sp.N(res.subs(t, x), 25))) < 1e-20
        assert abs(float(sp.N((h - wg * S - sum(parts)).subs(t, x), 25))) < 1e-20
        wf, lf = [float(v) for v in w], [float(v) for v in lam]
        num = spectrum_height(float(x), float(P), float(P / (2 * c)), float(vp), wf, lf, float(wg))
        assert float(num) == pytest.approx(float(sp.N(h.subs(t, x), 25)), rel=1e-12)


@pytest.mark.parametrize("af", [10e-9, 30e-9])
def test_one_element_spectrum_is_eq_a9(af: float) -> None:
    p = P0.replace(free_amplitude=af, duration=2e-3)
    ref = simulate(p, "linear")
    got = simulate(_with(p, CreepSpectrum.kelvin_voigt(2.0, 5.0)), "linear")
    np.testing.assert_allclose(got.height, ref.height, rtol=1e-11, atol=1e-12 * ref.height.max())
    assert got.summary.initial_growth_rate == pytest.approx(
        ref.summary.initial_growth_rate, rel=1e-12
    )
    pp = p_from_j0fext(p.polymer.j0_fext, p.tip.cutoff_distance)
    np.testing.assert_allclose(
        got.height[1:],
        a9_height(got.time[1:], pp, 1 / p.polymer.relaxation_time, af, 400e-9),
        rtol=1e-11,
    )


@pytest.mark.parametrize("af", [10e-9, 30e-9, 44e-9])
def test_spectrum_closed_form_solves_the_linearized_ode(af: float) -> None:
    """Against the continuous model run on the very equation (static_force="linearized")
    for three elements and a glassy part."""
    spec = CreepSpectrum((1.0, 3.0, 2.0), (2e-5, 1e-4, 8e-4), 0.5)
    p = _with(P0.replace(free_amplitude=af, duration=2e-3), spec)
    num = simulate(p, "kv", static_force="linearized", continuation="printed", steps_per_cycle=4)
    ana = simulate(p, "linear")
    n = min(num.time.size, ana.time.size)
    np.testing.assert_allclose(ana.time[:n], num.time[:n], rtol=1e-12)
    assert np.max(np.abs(num.height[:n] - ana.height[:n])) < 1e-7 * np.max(ana.height[:n])


def test_eq16_for_a_spectrum_is_the_creep_function() -> None:
    spec = CreepSpectrum((1.0, 1.0), (1e-5, 1e-4), 0.5)
    p = _with(P0.replace(duration=1e-3), spec)
    r = simulate(p, "linear", variant="eq16")
    w, lam, wg = p.polymer.creep_elements()
    P = p_from_j0fext(p.polymer.j0_fext, p.tip.cutoff_distance) / np.sqrt(10e-9)
    t = r.time[1:]
    expected = P * (wg + sum(wi * -np.expm1(-t / li) for wi, li in zip(w, lam, strict=True)))
    np.testing.assert_allclose(r.height[1:], expected, rtol=1e-13)
