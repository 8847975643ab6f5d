"""Residence fraction (Eqs. 6, 12, 15) and the Fourier series of the rectangular force (Eq. 7)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.typing import NDArray

from tapgrowth.errors import DomainError
from tapgrowth.physics import (
    fourier_coefficients,
    fourier_coefficients_printed,
    fourier_series,
    rectangular_pulse,
    residence_fraction,
    residence_fraction_linear,
)


def _measured_fraction(amp: float, dc: float, offset: float, n: int = 400_001) -> float:
    """Fraction of a period during which A(1 - cos wt) + s <= d_c, counted on a fine grid."""
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return float(np.mean(amp * (1 - np.cos(th)) + offset <= dc))


@given(amp=st.floats(1.6e-9, 100e-9), dc=st.floats(0.1e-9, 3e-9), offset=st.floats(0, 4e-9))
def test_residence_fraction_is_measured_fraction_and_bounded(
    amp: float, dc: float, offset: float
) -> None:
    phi = float(residence_fraction(amp, dc, offset))
    assert 0.0 <= phi <= 1.0
    assert phi == pytest.approx(_measured_fraction(amp, dc, offset), abs=2e-5)


def test_eq6_values() -> None:
    # A_f = 10 nm, d_c = 3 nm: arccos(0.7)/pi
    assert float(residence_fraction(10e-9, 3e-9)) == pytest.approx(math.acos(0.7) / math.pi)
    # the larger the amplitude, the shorter the residence
    a = np.linspace(2e-9, 50e-9, 100)
    assert np.all(np.diff(residence_fraction(a, 3e-9)) < 0)
    assert float(residence_fraction(1.5e-9, 3e-9)) == pytest.approx(1.0)


def test_collapse_domain_error() -> None:
    with pytest.raises(DomainError, match="collapse"):
        residence_fraction(1.4e-9, 3e-9)
    assert float(residence_fraction(1.4e-9, 3e-9, clip=True)) == 1.0


def test_linearized_residence_is_first_order() -> None:
    dc = 3e-9
    for af in (30e-9, 300e-9, 3000e-9):
        exact = float(residence_fraction(af, dc))
        lin = float(residence_fraction_linear(0.0, af, dc))
        # arccos(1 - x) = sqrt(2x)(1 + x/12 + ...)
        assert exact / lin - 1 == pytest.approx(dc / af / 12, rel=0.05)
    z = 0.5e-9
    af = 300e-9
    d_exact = float(residence_fraction(af - z, dc)) - float(residence_fraction(af, dc))
    d_lin = float(residence_fraction_linear(z, af, dc)) - float(
        residence_fraction_linear(0, af, dc)
    )
    assert d_lin == pytest.approx(d_exact, rel=0.02)


def _numeric_cosine_coefficients(
    f: Callable[[NDArray[np.float64]], NDArray[np.float64]], n_terms: int, n: int = 2**16
) -> NDArray[np.float64]:
    t = np.arange(n) / n  # T = 1
    y = f(t)
    return np.array(
        [np.mean(y)] + [2 * np.mean(y * np.cos(2 * np.pi * k * t)) for k in range(1, n_terms + 1)]
    )


def test_centred_pulse_coefficients() -> None:
    phi = 0.2532
    c = fourier_coefficients(phi, 30)
    numeric = _numeric_cosine_coefficients(lambda t: rectangular_pulse(t, 1.0, phi), 30)
    assert np.allclose(c, numeric, atol=2e-4)
    # the series converges to the pulse in mean square
    t = np.linspace(0, 1, 20001)
    pulse = rectangular_pulse(t, 1.0, phi)
    errs = [
        np.mean((fourier_series(t, 1.0, fourier_coefficients(phi, n)) - pulse) ** 2)
        for n in (10, 100, 1000)
    ]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-3


def test_printed_eq7_coefficients_are_the_cosine_half_of_an_uncentred_pulse() -> None:
    phi = 0.2532
    printed = fourier_coefficients_printed(phi, 30)

    def shifted(t: NDArray[np.float64]) -> NDArray[np.float64]:  # pulse on [0, tau_res]
        return (np.mod(t, 1.0) < phi).astype(float)

    assert np.allclose(printed, _numeric_cosine_coefficients(shifted, 30), atol=2e-4)
    assert not np.allclose(printed, fourier_coefficients(phi, 30), atol=1e-2)
    # without its sine terms the printed series does not converge to any pulse
    t = np.linspace(0, 1, 20001)
    s = fourier_series(t, 1.0, fourier_coefficients_printed(phi, 1000))
    assert np.mean((s - rectangular_pulse(t, 1.0, phi)) ** 2) > 0.05
    assert np.mean((s - shifted(t)) ** 2) > 0.05
