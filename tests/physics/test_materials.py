"""Prony spectra: closed forms, exact interconversion, numerical Laplace inversion, WLF, files."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from tapgrowth.errors import DataError, DomainError, ParameterError
from tapgrowth.materials import WLF, CreepSpectrum, RelaxationSpectrum, read_prony_file
from tapgrowth.physics import creep_compliance, sls_creep_compliance

PIB = Path(__file__).parents[1] / "data" / "prony" / "PIB.txt"


def test_standard_linear_solid_closed_form() -> None:
    """Zener solid: the retardation time is τ G_g/G_e, J_g = 1/G_g, J_e = 1/G_e (Tschoegl
    Table 3.4-1)."""
    ge, gg, tau = 1e6, 1e9, 1e-3
    c = RelaxationSpectrum.standard_linear_solid(ge, gg, tau).to_creep()
    assert c.times[0] == pytest.approx(tau * gg / ge, rel=1e-14)
    assert c.glassy_compliance == pytest.approx(1 / gg, rel=1e-15)
    assert c.equilibrium_compliance == pytest.approx(1 / ge, rel=1e-14)
    t = np.linspace(0, 5.0, 11)
    ref = sls_creep_compliance(t, 1 / gg, 1 / ge, tau * gg / ge)
    np.testing.assert_allclose(c.compliance(t), ref, rtol=1e-13)


def test_maxwell_fluid_creeps_linearly() -> None:
    """A single Maxwell element G(t) = G e^{−t/τ}: J(t) = 1/G + t/(G τ)."""
    c = RelaxationSpectrum((2e6,), (1e-2,)).to_creep()
    assert c.compliances == ()
    assert c.glassy_compliance == pytest.approx(0.5e-6, rel=1e-15)
    assert c.fluidity == pytest.approx(1 / (2e6 * 1e-2), rel=1e-15)
    back = c.to_relaxation()
    assert back.moduli[0] == pytest.approx(2e6, rel=1e-14)
    assert back.times[0] == pytest.approx(1e-2, rel=1e-14)
    assert back.equilibrium_modulus == 0.0


def test_kelvin_voigt_is_eq9_and_has_no_prony_relaxation() -> None:
    kv = CreepSpectrum.kelvin_voigt(1.0, 143e-6)
    t = np.linspace(0, 1e-3, 17)
    np.testing.assert_array_equal(kv.compliance(t), creep_compliance(t, 1.0, 143e-6))
    with pytest.raises(DomainError, match="Dirac"):
        kv.to_relaxation()


@pytest.mark.parametrize("ge", [0.0, 1e3])
def test_pib_round_trip(ge: float) -> None:
    """The 30-arm PIB spectrum (19 decades of τ) goes to creep and back to 1e-10."""
    r = read_prony_file(PIB, ge)
    assert len(r.moduli) == 30
    c = r.to_creep()
    assert len(c.compliances) == (30 if ge > 0 else 29)
    assert (c.fluidity > 0) == (ge == 0)
    back = c.to_relaxation()
    np.testing.assert_allclose(back.times, r.times, rtol=1e-12)
    np.testing.assert_allclose(back.moduli, r.moduli, rtol=1e-9)
    assert back.equilibrium_modulus == pytest.approx(ge, rel=1e-12)
    assert c.glassy_compliance == pytest.approx(1 / r.glassy_modulus, rel=1e-14)
    # J* G* = 1 at every frequency (Tschoegl Eq. 4.4-12), an independent identity
    w = np.logspace(-9, 13, 89)
    np.testing.assert_allclose(r.complex_modulus(w) * c.complex_compliance(w), 1.0, atol=1e-12)


def _spectrum_strategy() -> st.SearchStrategy[tuple[list[float], list[float], float]]:
    n = st.integers(1, 5)
    return n.flatmap(
        lambda k: st.tuples(
            st.lists(st.floats(1e3, 1e9), min_size=k, max_size=k),
            st.lists(st.floats(-6, 3), min_size=k, max_size=k, unique=True).filter(
                lambda xs: min(np.diff(sorted(xs)), default=1.0) > 1e-2
            ),
            st.floats(1e2, 1e8),
        )
    )


@settings(max_examples=60, deadline=None)
@given(_spectrum_strategy())
def test_round_trip_and_interlacing(spec: tuple[list[float], list[float], float]) -> None:
    g, logt, ge = spec
    r = RelaxationSpectrum(tuple(g), tuple(10.0**x for x in logt), ge)
    c = r.to_creep()
    # retardation times interlace: τ_k < λ_k < τ_{k+1} (Tschoegl 4.6)
    tau, lam = np.array(r.times), np.array(c.times)
    assert np.all(lam > tau) and np.all(lam[:-1] < tau[1:])
    assert c.equilibrium_compliance == pytest.approx(1 / ge, rel=1e-9)
    back = c.to_relaxation()
    np.testing.assert_allclose(back.times, r.times, rtol=1e-9)
    np.testing.assert_allclose(back.moduli, r.moduli, rtol=1e-7, atol=1e-9 * r.glassy_modulus)


def test_against_numerical_laplace_inversion() -> None:
    """J(t) from the exact interconversion against Talbot inversion of Ĵ(s) = 1/(s² Ĝ(s))."""
    r = RelaxationSpectrum((3e8, 1e8, 2e7), (1e-6, 1e-4, 1e-2), 1e6)
    c = r.to_creep()
    mpmath.mp.dps = 30

    def jhat(s: Any) -> Any:
        q = r.equilibrium_modulus + sum(
            mpmath.mpf(gi) * ti * s / (1 + ti * s) for gi, ti in zip(r.moduli, r.times, strict=True)
        )
        return 1 / (s * q)

    for t in (1e-7, 1e-5, 1e-3, 1e-1):
        num = float(mpmath.invertlaplace(jhat, t, method="talbot"))
        assert float(c.compliance(t)) == pytest.approx(num, rel=1e-9)


def test_convolution_identity() -> None:
    """∫_0^t G(t − s) J(s) ds = t (Tschoegl Eq. 4.1-15), by adaptive quadrature."""
    r = RelaxationSpectrum((5e8, 5e7), (1e-4, 1e-2), 1e6)
    c = r.to_creep()
    for t in (1e-4, 3e-3, 0.1):
        val, _ = quad(
            lambda s, t=t: float(r.modulus(t - s)) * float(c.compliance(s)),
            0,
            t,
            epsabs=0,
            epsrel=1e-12,
            limit=200,
            points=[t - 1e-4, t - 1e-2] if t > 1e-2 else None,
        )
        assert val == pytest.approx(t, rel=1e-9)


def test_creep_with_flow_to_relaxation_has_no_equilibrium_modulus() -> None:
    c = CreepSpectrum((1e-8,), (1e-3,), 1e-9, 1e-6)
    r = c.to_relaxation()
    assert r.equilibrium_modulus == 0.0 and len(r.moduli) == 2
    w = np.logspace(-3, 9, 25)
    np.testing.assert_allclose(r.complex_modulus(w) * c.complex_compliance(w), 1.0, atol=1e-12)


def test_scaled_and_shifted() -> None:
    c = CreepSpectrum.standard_linear_solid(1e-9, 1e-8, 1e-3)
    local = c.scaled(1 / 20e-9)  # 1/(GΦ), Eq. 8
    assert local.equilibrium_compliance == pytest.approx(1e-8 / 20e-9)
    s = c.shifted(10.0)
    assert float(s.compliance(1e-2)) == pytest.approx(float(c.compliance(1e-3)), rel=1e-15)
    r = RelaxationSpectrum((1.0,), (2.0,), 1.0).shifted(0.5)
    assert r.times == (1.0,)


def test_wlf() -> None:
    w = WLF.universal(200.0)
    assert w.shift_factor(200.0) == 1.0
    # T − T_g = C_2: log10 a_T = −C_1/2
    assert w.log10_shift(251.6) == pytest.approx(-8.72, rel=1e-14)
    assert w.log10_shift(190.0) == pytest.approx(17.44 * 10 / 41.6, rel=1e-14)
    with pytest.raises(DomainError, match="T_ref"):
        w.log10_shift(148.0)
    with pytest.raises(ParameterError, match="c2"):
        WLF(17.44, -1.0, 200.0)


def test_reader_comments_and_errors(tmp_path: Path) -> None:
    f = tmp_path / "s.txt"
    f.write_text("# tau G\n1e-3 1e6  # first\n\n1e-1\t2e5\n")
    r = read_prony_file(f, 10.0)
    assert r.times == (1e-3, 1e-1) and r.moduli == (1e6, 2e5)
    assert r.equilibrium_modulus == 10.0
    for text, msg in [
        ("", "no element"),
        ("1 2 3\n", "3 columns"),
        ("1e-3 x\n", "numeric"),
        ("-1e-3 1e6\n", "times"),
        ("1e-3 1e6\n1e-3 2e6\n", "distinct"),
        ("1e-3 -1\n", "amplitudes"),
    ]:
        f.write_text(text)
        with pytest.raises(DataError, match=msg) as exc:
            read_prony_file(f)
        assert str(f) in str(exc.value)
    with pytest.raises(DataError, match="cannot read"):
        read_prony_file(tmp_path / "missing.txt")


def test_bad_spectra() -> None:
    with pytest.raises(ParameterError, match="2 amplitudes but 1"):
        RelaxationSpectrum((1.0, 2.0), (1.0,))
    with pytest.raises(ParameterError, match="no material"):
        RelaxationSpectrum((), ())
    with pytest.raises(ParameterError, match="rigid"):
        CreepSpectrum((), ())
    with pytest.raises(ParameterError, match="glassy"):
        RelaxationSpectrum.standard_linear_solid(2.0, 1.0, 1.0)
    assert math.isinf(CreepSpectrum((), (), 1.0, 1.0).equilibrium_compliance)


def test_all_zero_spectra_are_refused_not_divided_by() -> None:
    """An all-zero Prony series (G_e = 0) or creep series (J_g = φ = 0) is no material: a
    ParameterError saying so, not a ZeroDivisionError in the conversion (issue 18)."""
    with pytest.raises(ParameterError, match="every G_i is 0"):
        RelaxationSpectrum((0.0, 0.0), (1e-3, 1e-2))
    with pytest.raises(ParameterError, match="every J_i is 0"):
        CreepSpectrum((0.0, 0.0), (1e-3, 1e-2))
    # one non-zero modulus is a material, and converts
    c = RelaxationSpectrum((0.0, 1e6), (1e-3, 1e-2), 1e5).to_creep()
    assert c.equilibrium_compliance == pytest.approx(1 / 1e5, rel=1e-12)


def test_wlf_just_above_the_pole_is_a_domain_error_naming_the_lowest_temperature() -> None:
    """log10 a_T = −C1 ΔT/(C2 + ΔT) passes 308 (the float range) just above T_ref − C2: a
    DomainError naming the lowest temperature allowed, where log10 a_T = 308 exactly."""
    w = WLF.universal(200.0)
    with pytest.raises(DomainError, match="allowed T >= ") as info:
        w.shift_factor(200.0 - 51.6 + 1e-3)
    lowest = float(str(info.value).split("allowed T >= ")[1].split(" K")[0])
    above = lowest + 1e-4  # K; d log10 a_T/dT is about −118 per K there
    assert w.log10_shift(above) == pytest.approx(308, abs=0.05)
    assert w.log10_shift(above) <= 308
    assert math.isfinite(w.shift_factor(above))
