"""Eq. 1, its phase, the ring-down time and the adiabatic limits of Sec. III.A."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from tapgrowth.params import Cantilever
from tapgrowth.physics import adiabatic_rate_limits, free_amplitude, free_phase, ring_down_time


def test_free_amplitude_limits() -> None:
    wr, q = 2 * math.pi * 300e3, 400.0
    beta = wr / (2 * q)
    a = 1e-10
    assert free_amplitude(a, wr, wr, beta) == pytest.approx(q * a, rel=1e-12)
    assert free_amplitude(a, 1e-3 * wr, wr, beta) == pytest.approx(a, rel=1e-5)
    assert free_phase(wr, wr, beta) == pytest.approx(math.pi / 2)
    assert free_phase(1e-3 * wr, wr, beta) == pytest.approx(0.0, abs=1e-5)
    assert free_phase(1e3 * wr, wr, beta) == pytest.approx(math.pi, abs=1e-5)


def test_free_amplitude_against_time_integration() -> None:
    """Steady state of x'' + 2βx' + ω_r² x = a ω_r² cos ωt, integrated independently."""
    wr, beta, w, a = 2 * math.pi, 0.05, 2 * math.pi * 0.97, 1.0

    def rhs(t: float, y: NDArray[np.float64]) -> list[float]:
        return [y[1], -2 * beta * y[1] - wr**2 * y[0] + a * wr**2 * math.cos(w * t)]

    t_end = 40 / beta  # many ring-down times
    sol = solve_ivp(rhs, (0, t_end), [0, 0], rtol=1e-10, atol=1e-12, dense_output=True)
    t = np.linspace(t_end - 2 * 2 * math.pi / w, t_end, 4000, endpoint=False)
    x = sol.sol(t)[0]
    # lock-in: x = A cos(wt - phi)
    c = 2 * np.mean(x * np.cos(w * t))
    s = 2 * np.mean(x * np.sin(w * t))
    assert math.hypot(c, s) == pytest.approx(float(free_amplitude(a, w, wr, beta)), rel=1e-4)
    assert math.atan2(s, c) == pytest.approx(float(free_phase(w, wr, beta)), abs=1e-4)


def test_ring_down_time_matches_paper_and_exposes_beta_misprint() -> None:
    lever = Cantilever()
    tau = ring_down_time(lever)
    # Sec. III.A: "the relaxation time of the oscillator is 1/beta = tau = 4.9e-4 s"
    assert tau == pytest.approx(4.9e-4, rel=0.01)
    # The paper's "beta = nu_r/2Q" (Sec. II.B) would give a time 2*pi longer:
    assert 1 / (lever.resonance_frequency / (2 * lever.quality_factor)) == pytest.approx(
        3.07e-3, rel=0.01
    )
    assert lever.ring_down_time == pytest.approx(tau)


def test_ring_down_time_against_free_decay() -> None:
    """Amplitude of an undriven damped oscillator decays as exp(-t/tau) with tau = 2Q/omega_r."""
    lever = Cantilever(resonance_frequency=1.0, quality_factor=20.0)
    wr = lever.angular_resonance
    beta = wr / (2 * lever.quality_factor)

    def rhs(t: float, y: NDArray[np.float64]) -> list[float]:
        return [y[1], -2 * beta * y[1] - wr**2 * y[0]]

    tau = ring_down_time(lever)
    sol = solve_ivp(rhs, (0, 3 * tau), [1.0, 0.0], rtol=1e-11, atol=1e-13, dense_output=True)
    t = np.linspace(2 * tau, 3 * tau, 20001)
    x, v = sol.sol(t)
    energy = 0.5 * v**2 + 0.5 * wr**2 * x**2
    amp = np.sqrt(2 * energy) / wr
    # amplitude envelope ratio over one tau
    assert amp[-1] / amp[0] == pytest.approx(math.exp(-1), rel=2e-2)


def test_adiabatic_limits_paper_numbers() -> None:
    lin, nonlin = adiabatic_rate_limits(10e-9, Cantilever())
    assert lin == pytest.approx(2e-5, rel=0.05)  # 2e4 nm/s
    assert nonlin == pytest.approx(3e-3, rel=0.05)  # 3e6 nm/s
    assert Cantilever().period == pytest.approx(3.4e-6, rel=0.01)
