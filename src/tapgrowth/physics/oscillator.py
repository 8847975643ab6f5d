"""The driven damped oscillator: Eq. 1, its phase, ring-down time and the limits of Eq. 3."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth.params import Cantilever

__all__ = ["adiabatic_rate_limits", "free_amplitude", "free_phase", "ring_down_time"]


def free_amplitude(
    drive_amplitude: ArrayLike,
    drive_angular_frequency: ArrayLike,
    resonance_angular_frequency: float,
    damping_rate: float,
) -> NDArray[np.float64]:
    """Free oscillation amplitude [m], Eq. 1.

    A_f(ω) = a ω_r² / sqrt((ω_r² − ω²)² + (2βω)²)

    with a the drive (piezo) amplitude [m], ω the drive and ω_r the resonance angular
    frequency [rad/s], β = ω_r/(2Q) the damping rate [1/s].  At ω = ω_r, A_f = Q a.
    """
    a = np.asarray(drive_amplitude, dtype=float)
    w = np.asarray(drive_angular_frequency, dtype=float)
    wr = float(resonance_angular_frequency)
    return a * wr**2 / np.sqrt((wr**2 - w**2) ** 2 + (2.0 * damping_rate * w) ** 2)


def free_phase(
    drive_angular_frequency: ArrayLike, resonance_angular_frequency: float, damping_rate: float
) -> NDArray[np.float64]:
    """Phase lag of the free oscillation behind the drive [rad], companion of Eq. 1.

    φ = atan2(2βω, ω_r² − ω²) ∈ [0, π]; φ = π/2 at resonance.  Convention: the tip moves as
    A cos(ωt − φ) when the drive is a cos(ωt).
    """
    w = np.asarray(drive_angular_frequency, dtype=float)
    wr = float(resonance_angular_frequency)
    return np.arctan2(2.0 * damping_rate * w, wr**2 - w**2)


def ring_down_time(cantilever: Cantilever) -> float:
    """Relaxation time of the oscillation amplitude τ = 1/β = 2Q/ω_r [s] (Sec. III.A).

    With ν_r = 293.23 kHz and Q = 450 this is 4.88e-4 s: the paper's τ = 4.9e-4 s.  The paper
    writes β = ν_r/2Q, which would give 3.07e-3 s; its number needs β = ω_r/2Q.
    """
    return 2.0 * cantilever.quality_factor / cantilever.angular_resonance


def adiabatic_rate_limits(amplitude: float, cantilever: Cantilever) -> tuple[float, float]:
    """The two adiabatic bounds on dh/dt of Eq. 3 and Sec. III.A [m/s].

    Returns ``(A/τ, A/T)``: the linear-response bound with τ the ring-down time, and the
    nonlinear (intermittent contact) bound with T the drive period.  For A = 10 nm these are
    2.05e4 nm/s and 2.93e6 nm/s (the paper: 2e4 and 3e6 nm/s).
    """
    return amplitude / ring_down_time(cantilever), amplitude / cantilever.period
