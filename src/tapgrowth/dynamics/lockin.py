"""Lock-in demodulation: first-harmonic amplitude and phase lag behind the drive.

Convention (used by every output of :mod:`tapgrowth.dynamics`): the drive force is
F_d cos(ωt); the tip moves as z(t) = z̄ + A cos(ωt − φ) + higher harmonics.  The lock-in
components over a whole number of periods are

    X = (2/T_w) ∫ z cos(ωt) dt = A cos φ,      Y = (2/T_w) ∫ z sin(ωt) dt = A sin φ,

so A = sqrt(X² + Y²) and φ = atan2(Y, X): the phase **lag** of the tip behind the drive,
in degrees, 90° for a free cantilever driven at resonance, between 0° and 180° for a free
cantilever (Eq. 1's companion :func:`tapgrowth.physics.oscillator.free_phase`).  Phases are
reported in [−90°, 270°) so that the physical range 0-180° never wraps.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth.errors import ParameterError

__all__ = ["amplitude_phase", "demodulate", "wrap_phase_deg"]


def wrap_phase_deg(phase_deg: ArrayLike) -> NDArray[np.float64]:
    """Wrap phases [deg] into [−90, 270)."""
    p = np.asarray(phase_deg, dtype=float)
    result: NDArray[np.float64] = np.mod(p + 90.0, 360.0) - 90.0
    return result


def amplitude_phase(x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(A, φ [deg]) from the lock-in components X = A cos φ, Y = A sin φ."""
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    return np.hypot(xa, ya), wrap_phase_deg(np.degrees(np.arctan2(ya, xa)))


def demodulate(time: ArrayLike, signal: ArrayLike, frequency: float) -> tuple[float, float, float]:
    """Demodulate a uniformly sampled ``signal`` at ``frequency`` [Hz] over ``time`` [s].

    Returns (amplitude, phase lag [deg], mean).  The samples should span a whole number of
    periods (t_0 … t_0 + nT − Δt); then the rectangle sums are exact for every harmonic below
    the Nyquist frequency.  The phase is referred to cos(2π f t) at the absolute times given.
    """
    t = np.asarray(time, dtype=float)
    s = np.asarray(signal, dtype=float)
    if t.shape != s.shape or t.ndim != 1 or t.size < 4:
        raise ParameterError(
            "demodulate: time and signal must be 1-D arrays of the same length ≥ 4"
        )
    w = 2.0 * np.pi * frequency * t
    mean = float(s.mean())
    x = 2.0 * float(np.mean(s * np.cos(w)))
    y = 2.0 * float(np.mean(s * np.sin(w)))
    a, p = amplitude_phase(x, y)
    return float(a), float(p), mean
