"""The driven damped oscillator: Eq. 1, its phase, ring-down time and the limits of Eq. 3."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth._jit import numba
from tapgrowth.params import Cantilever

__all__ = [
    "adiabatic_rate_limits",
    "free_amplitude",
    "free_amplitude_scalar",
    "free_phase",
    "free_phase_scalar",
    "ring_down_time",
]


@numba.njit(cache=True, error_model="numpy")
def free_amplitude_scalar(
    drive_amplitude: float,
    drive_angular_frequency: float,
    resonance_angular_frequency: float,
    damping_rate: float,
) -> float:
    """Free oscillation amplitude [m], Eq. 1, at one drive amplitude a [m] and angular
    frequency ω [rad/s]: A_f = a ω_r² / sqrt((ω_r² − ω²)² + (2βω)²) (array form
    :func:`free_amplitude`, see there)."""
    wr2 = resonance_angular_frequency * resonance_angular_frequency
    det = wr2 - drive_angular_frequency * drive_angular_frequency
    dmp = 2.0 * damping_rate * drive_angular_frequency
    return drive_amplitude * wr2 / math.sqrt(det * det + dmp * dmp)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _free_amplitude_u(
    drive_amplitude: float,
    drive_angular_frequency: float,
    resonance_angular_frequency: float,
    damping_rate: float,
) -> float:  # pragma: no cover - compiled
    return free_amplitude_scalar(
        drive_amplitude, drive_angular_frequency, resonance_angular_frequency, damping_rate
    )


def free_amplitude(
    drive_amplitude: ArrayLike,
    drive_angular_frequency: ArrayLike,
    resonance_angular_frequency: float,
    damping_rate: float,
) -> NDArray[np.float64]:
    """Free oscillation amplitude [m], Eq. 1.

    A_f(ω) = a ω_r² / sqrt((ω_r² − ω²)² + (2βω)²)

    with a the drive (piezo) amplitude [m], ω the drive and ω_r the resonance angular
    frequency [rad/s], β = ω_r/(2Q) the damping rate [1/s].  At ω = ω_r, A_f = Q a.  The
    stationary amplitude of the driven damped oscillator ẍ + 2βẋ + ω_r² x = a ω_r² cos ωt.
    The array form of :func:`free_amplitude_scalar`.
    """
    return _free_amplitude_u(  # type: ignore[no-any-return]
        np.asarray(drive_amplitude, dtype=float),
        np.asarray(drive_angular_frequency, dtype=float),
        float(resonance_angular_frequency),
        float(damping_rate),
    )


@numba.njit(cache=True, error_model="numpy")
def free_phase_scalar(
    drive_angular_frequency: float, resonance_angular_frequency: float, damping_rate: float
) -> float:
    """Phase lag of the free oscillation behind the drive [rad] at one ω, companion of Eq. 1:
    atan2(2βω, ω_r² − ω²) (array form :func:`free_phase`, see there)."""
    return math.atan2(
        2.0 * damping_rate * drive_angular_frequency,
        resonance_angular_frequency * resonance_angular_frequency
        - drive_angular_frequency * drive_angular_frequency,
    )


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _free_phase_u(
    drive_angular_frequency: float, resonance_angular_frequency: float, damping_rate: float
) -> float:  # pragma: no cover - compiled
    return free_phase_scalar(drive_angular_frequency, resonance_angular_frequency, damping_rate)


def free_phase(
    drive_angular_frequency: ArrayLike, resonance_angular_frequency: float, damping_rate: float
) -> NDArray[np.float64]:
    """Phase lag of the free oscillation behind the drive [rad], companion of Eq. 1.

    φ = atan2(2βω, ω_r² − ω²) ∈ [0, π]; φ = π/2 at resonance.  Convention: the tip moves as
    A cos(ωt − φ) when the drive is a cos(ωt).  The array form of :func:`free_phase_scalar`.
    """
    return _free_phase_u(  # type: ignore[no-any-return]
        np.asarray(drive_angular_frequency, dtype=float),
        float(resonance_angular_frequency),
        float(damping_rate),
    )


def ring_down_time(cantilever: Cantilever) -> float:
    """Relaxation time of the oscillation amplitude τ = 1/β = 2Q/ω_r [s] (Sec. III.A).

    With ν_r = 293.23 kHz and Q = 450 this is 4.88e-4 s: the paper's τ = 4.9e-4 s.  The paper
    writes β = ν_r/2Q, which would give 3.07e-3 s; its number needs β = ω_r/2Q.
    """
    return cantilever.ring_down_time  # 1/β, written once (params.Cantilever)


def adiabatic_rate_limits(amplitude: float, cantilever: Cantilever) -> tuple[float, float]:
    """The two adiabatic bounds on dh/dt of Eq. 3 and Sec. III.A [m/s].

    Returns ``(A/τ, A/T)``: the linear-response bound with τ the ring-down time, and the
    nonlinear (intermittent contact) bound with T the drive period.  For A = 10 nm these are
    2.05e4 nm/s and 2.93e6 nm/s (the paper: 2e4 and 3e6 nm/s).
    """
    return amplitude / ring_down_time(cantilever), amplitude / cantilever.period
